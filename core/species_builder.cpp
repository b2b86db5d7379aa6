#include "core/species_builder.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/csv_reader.h"
#include "core/number_text.h"
#include "core/species_table.h"

namespace xmogen {

namespace {

// Family from the genus of the scientific name: used by captions ("the big cat") and kept in the
// table so a reader can see which relatives a species has.
const std::map<std::string, std::string>& genusFamilies() {
  static const std::map<std::string, std::string> table{
      {"Homo", "human"},
      {"Felis", "felid"},
      {"Panthera", "felid"},
      {"Acinonyx", "felid"},
      {"Lynx", "felid"},
      {"Puma", "felid"},
      {"Canis", "canid"},
      {"Vulpes", "canid"},
      {"Equus", "equid"},
      {"Bos", "bovid"},
      {"Bison", "bovid"},
      {"Bubalus", "bovid"},
      {"Capra", "bovid"},
      {"Ovis", "bovid"},
      {"Aepyceros", "bovid"},
      {"Eudorcas", "bovid"},
      {"Connochaetes", "bovid"},
      {"Cervus", "cervid"},
      {"Odocoileus", "cervid"},
      {"Alces", "cervid"},
      {"Rangifer", "cervid"},
      {"Ursus", "ursid"},
      {"Ailuropoda", "ursid"},
      {"Loxodonta", "elephantid"},
      {"Elephas", "elephantid"},
      {"Giraffa", "giraffid"},
      {"Okapia", "giraffid"},
      {"Camelus", "camelid"},
      {"Lama", "camelid"},
      {"Hippopotamus", "hippopotamid"},
      {"Ceratotherium", "rhinocerotid"},
      {"Sus", "suid"},
      {"Oryctolagus", "leporid"},
      {"Lepus", "leporid"},
      {"Hydrochoerus", "rodent"},
      {"Sciurus", "rodent"},
      {"Rattus", "rodent"},
      {"Procyon", "procyonid"},
      {"Meles", "mustelid"},
      {"Lutra", "mustelid"},
      {"Osphranter", "macropodid"},
      {"Macropus", "macropodid"},
      {"Crocuta", "hyaenid"},
      {"Suricata", "herpestid"},
      {"Varanus", "varanid"},
      {"Crocodylus", "crocodylid"},
  };
  return table;
}

const char* const kGaitVocabulary[] = {"walk",   "amble", "pace", "trot", "canter",
                                       "gallop", "bound", "hop",  "run",  "skip"};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The CSV's gait column is prose ("walk (4-beat lateral); trot; pace/amble (gaited breeds
// only); NO trot or gallop"). Rules: items are separated by ';'; an item starting with "no " is a
// denial; an item whose parenthesis says "only" applies to a subgroup, not the typical animal;
// gait words are read from the text before the parenthesis.
std::vector<std::string> parseGaits(const std::string& text) {
  std::vector<std::string> gaits;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ';')) {
    item = lower(item);
    const size_t first = item.find_first_not_of(' ');
    if (first == std::string::npos) continue;
    item = item.substr(first);
    if (item.rfind("no ", 0) == 0) continue;
    const size_t paren = item.find('(');
    if (paren != std::string::npos && item.find("only", paren) != std::string::npos) continue;
    std::string head = item.substr(0, paren);
    std::string word;
    for (size_t i = 0; i <= head.size(); ++i) {
      const char c = i < head.size() ? head[i] : ' ';
      if (std::isalpha(static_cast<unsigned char>(c))) {
        word += c;
        continue;
      }
      for (const char* g : kGaitVocabulary)
        if (word == g && std::find(gaits.begin(), gaits.end(), word) == gaits.end())
          gaits.push_back(word);
      word.clear();
    }
  }
  return gaits;
}

class RowReader {
 public:
  RowReader(const std::map<std::string, std::string>& row, std::string where)
      : row_(row), where_(std::move(where)) {}

  const std::string& text(const std::string& column) const {
    auto it = row_.find(column);
    if (it == row_.end() || it->second.empty())
      throw std::runtime_error(where_ + ": column '" + column + "' is empty, expected a value");
    return it->second;
  }
  double metres(const std::string& column) const {
    const std::string& s = text(column);
    const std::optional<double> v = parseFiniteNumber(s);
    if (!v || *v < 0)
      throw std::runtime_error(where_ + ": column '" + column + "' is '" + s +
                               "', expected a non-negative number");
    return *v;
  }
  bool present(const std::string& column) const {
    auto it = row_.find(column);
    return it != row_.end() && !it->second.empty();
  }

 private:
  const std::map<std::string, std::string>& row_;
  std::string where_;
};

// Bone b of joint j gets length `len` along its rest direction; helper to name the index.
void setBone(BoneLengths& b, int joint, double len) { b[joint - 1] = len; }
void setPair(BoneLengths& b, int left_joint, double len) {
  setBone(b, left_joint, len);
  setBone(b, jointTable()[left_joint].mirror, len);
}

// Humans: Winter's segment fractions in the CSV; trunk split with SMPL-like proportions
// (pelvis->spine1 22%, ->spine2 26%, ->spine3 11%, ->neck base 41%).
BoneLengths humanBones(const RowReader& r) {
  const auto& dirs = restDirections(BodyPlan::kBiped);
  BoneLengths b{};
  // Hip joint centres sit about 27% of the bitrochanteric width either side of the midline.
  const double hip_lateral = 0.27 * r.metres("hip_width");
  setPair(b, kLeftHip, hip_lateral / dirs[kLeftHip - 1].x);
  setPair(b, kLeftKnee, r.metres("upper_hindleg"));
  setPair(b, kLeftAnkle, r.metres("lower_hindleg"));
  // Our foot joint is the ball of the foot (as HumanML3D's), ~55% of the foot length from the
  // ankle.
  setPair(b, kLeftFoot, 0.55 * r.metres("hind_metatarsal_foot"));
  const double trunk = r.metres("trunk_length");
  setBone(b, kSpine1, 0.22 * trunk);
  setBone(b, kSpine2, 0.26 * trunk);
  setBone(b, kSpine3, 0.11 * trunk);
  setBone(b, kNeck, 0.41 * trunk);
  setBone(b, kHead, r.metres("neck_length_estimate") + 0.25 * r.metres("head_length_estimate"));
  // Shoulder joints 2 cm inside the acromia; 40% of that span is the collar, 60% the shoulder.
  const double shoulder_lateral = 0.5 * r.metres("shoulder_width") - 0.02;
  setPair(b, kLeftCollar, 0.4 * shoulder_lateral / dirs[kLeftCollar - 1].x);
  setPair(b, kLeftShoulder, 0.6 * shoulder_lateral / dirs[kLeftShoulder - 1].x);
  setPair(b, kLeftElbow, r.metres("upper_foreleg"));
  setPair(b, kLeftWrist, r.metres("lower_foreleg"));
  return b;  // tail bones stay 0
}

// Quadrupeds: see core/skeleton.cpp for what each joint means on a four-legged body.
BoneLengths quadrupedBones(const RowReader& r) {
  const auto& dirs = restDirections(BodyPlan::kQuadruped);
  BoneLengths b{};
  const double withers = r.metres("shoulder_height");
  const double hip_height = r.metres("hip_height");
  // Widths are not in the CSV for animals: hip joints ~14% of hip height from the midline, top
  // of the scapulae ~8% of withers height (careful estimates from skeletal photographs).
  setPair(b, kLeftHip, 0.14 * hip_height / dirs[kLeftHip - 1].x);
  setPair(b, kLeftKnee, r.metres("upper_hindleg"));
  setPair(b, kLeftAnkle, r.metres("lower_hindleg"));
  setPair(b, kLeftFoot, r.metres("hind_metatarsal_foot"));
  const double collar = 0.08 * withers / dirs[kLeftCollar - 1].x;
  setPair(b, kLeftCollar, collar);
  const double humerus = r.metres("upper_foreleg");
  const double distal = r.metres("lower_foreleg") + r.metres("fore_foot");
  setPair(b, kLeftElbow, humerus);
  setPair(b, kLeftWrist, distal);
  // The scapula takes up what the limb below does not reach of the withers height in the rest
  // pose; at least 10% of it so a mis-measured row cannot fold the shoulder away.
  const double below = -dirs[kLeftCollar - 1].y * collar - dirs[kLeftElbow - 1].y * humerus -
                       dirs[kLeftWrist - 1].y * distal;
  setPair(b, kLeftShoulder,
          std::max(0.1 * withers, (withers - below) / -dirs[kLeftShoulder - 1].y));
  // Trunk from rump to withers: nose-to-tail-base length minus the horizontal reach of the neck
  // and the whole head; at least 30% of the body length.
  const double neck = r.metres("neck_length_estimate");
  const double head = r.metres("head_length_estimate");
  const double body = r.metres("head_body_length");
  const double trunk =
      std::max(0.3 * body, body - dirs[kNeck - 1].z * neck - dirs[kHead - 1].z * head);
  setBone(b, kSpine1, 0.35 * trunk);
  setBone(b, kSpine2, 0.35 * trunk);
  setBone(b, kSpine3, 0.30 * trunk);
  setBone(b, kNeck, neck);
  // The head joint is the head's centre, 60% of its length ahead of the poll.
  setBone(b, kHead, 0.6 * head);
  const double tail = r.metres("tail_length");
  setBone(b, kTail1, 0.40 * tail);
  setBone(b, kTail2, 0.33 * tail);
  setBone(b, kTail3, 0.27 * tail);
  return b;
}

}  // namespace

std::vector<Species> buildSpeciesFromCsv(const std::filesystem::path& csv_path) {
  const CsvTable table = readCsv(csv_path);
  std::vector<Species> out;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::string where = csv_path.string() + ":" + std::to_string(table.line_numbers[i]);
    const RowReader r(table.rows[i], where);
    Species s;
    s.id = r.text("species");
    s.display_name = r.text("common_name");
    s.scientific_name = r.text("scientific_name");
    s.wordnet_lemma = r.text("wordnet_lemma");
    const std::string genus = s.scientific_name.substr(0, s.scientific_name.find(' '));
    auto fam = genusFamilies().find(genus);
    if (fam == genusFamilies().end())
      throw std::runtime_error(where + ": genus '" + genus +
                               "' has no family in species_builder.cpp; add it there");
    s.family = fam->second;
    // The CSV's 'hopper' (kangaroo) and 'sprawler' (lizards, crocodiles) walk on four limbs:
    // they share the quadruped skeleton; the zoo gives them their own gaits.
    const std::string plan = r.text("body_plan");
    if (plan == "biped") {
      s.plan = BodyPlan::kBiped;
    } else if (plan == "quadruped" || plan == "hopper" || plan == "sprawler") {
      s.plan = BodyPlan::kQuadruped;
    } else {
      throw std::runtime_error(where + ": column 'body_plan' is '" + plan +
                               "', expected biped, quadruped, hopper or sprawler");
    }
    s.bones = s.plan == BodyPlan::kBiped ? humanBones(r) : quadrupedBones(r);
    s.has_tail = s.bones[kTail1 - 1] > 0;
    s.shoulder_height_m = r.metres("shoulder_height");
    s.hip_height_m = r.metres("hip_height");
    s.mass_kg = r.metres("mass_kg");
    s.gait.walk_speed_mps = r.metres("typical_walk_speed_m_s");
    s.gait.top_speed_mps = r.metres("top_speed_m_s");
    // Species that never trot (giraffes) have no trot speed in the CSV; their intermediate speed
    // is taken as the geometric mean of walk and top speed, between the two as for trotters.
    s.gait.trot_speed_mps = r.present("typical_trot_speed_m_s")
                                ? r.metres("typical_trot_speed_m_s")
                                : std::sqrt(s.gait.walk_speed_mps * s.gait.top_speed_mps);
    const std::string gait_text = r.text("gaits");
    s.gait.gaits = parseGaits(gait_text);
    if (s.gait.gaits.empty())
      throw std::runtime_error(where + ": column 'gaits' names no known gait: '" + gait_text + "'");
    // Elephants say "cannot jump"; animals over a tonne do not leave the ground with all feet.
    s.gait.can_jump = lower(gait_text).find("cannot jump") == std::string::npos && s.mass_kg < 1000;
    s.source = r.present("source") ? r.text("source") : "";
    // The table's rules, here where the CSV line can be named (species.h).
    validateSpecies(s, where);
    for (const Species& earlier : out)
      if (earlier.id == s.id)
        throw std::runtime_error(where + ": species '" + s.id + "' appears twice");
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace xmogen
