// How captions name the species. Every name must be true of the animal in the clip, so nouns
// come from three tables: species nouns keyed by id ("tiger", "bengal tiger"), descriptors that
// hold for that species only ("large striped cat"), and family nouns that hold for every member
// of the family ("feline" for felids, but "big cat" only for the Panthera species, listed with
// them). Unknown ids (species a user invents) fall back to the cleaned display name.
#include <algorithm>
#include <cctype>
#include <map>

#include "core/zoo_caption.h"

namespace xmogen::caption {

namespace {

struct SpeciesNouns {
  std::vector<std::string> nouns;        // "a X" and "the X"
  std::vector<std::string> descriptors;  // "a X" and "the X", used less often
  std::vector<std::string> definite;     // only as "the X" (family-like nouns: "the big cat")
};

// Keyed by species id (the `species` column of ../shared/species/measurements.csv).
const std::map<std::string, SpeciesNouns>& animalTable() {
  static const std::map<std::string, SpeciesNouns> table = {
      // felids
      {"domestic_cat", {{"cat", "house cat", "domestic cat"}, {"small cat"}, {"kitty"}}},
      {"lion", {{"lion", "male lion"}, {"large maned cat", "maned lion"}, {"big cat"}}},
      {"tiger", {{"tiger", "bengal tiger"}, {"large striped cat", "striped big cat"}, {"big cat"}}},
      {"leopard", {{"leopard"}, {"spotted big cat", "spotted cat"}, {"big cat"}}},
      {"cheetah", {{"cheetah"}, {"slender spotted cat", "spotted cat"}, {}}},
      {"eurasian_lynx", {{"lynx", "eurasian lynx"}, {"short-tailed wild cat", "wild cat"}, {}}},
      {"jaguar", {{"jaguar"}, {"spotted big cat", "stocky spotted cat"}, {"big cat"}}},
      {"puma", {{"puma", "cougar", "mountain lion"}, {"large tawny cat", "large cat"}, {}}},
      // canids
      {"dog_labrador",
       {{"dog", "labrador", "labrador retriever", "retriever"}, {"medium-sized dog"}, {}}},
      {"dog_terrier",
       {{"terrier", "jack russell terrier", "dog"}, {"small dog", "little dog"}, {}}},
      {"dog_great_dane", {{"great dane", "dog"}, {"large dog", "big dog"}, {}}},
      {"gray_wolf", {{"wolf", "gray wolf", "grey wolf"}, {"wild canine"}, {}}},
      {"red_fox", {{"fox", "red fox"}, {"small wild canine", "bushy-tailed fox"}, {}}},
      {"coyote", {{"coyote"}, {"wild canine", "prairie wolf"}, {}}},
      {"golden_jackal", {{"jackal", "golden jackal"}, {"small wild canine"}, {}}},
      // equids
      {"horse", {{"horse", "thoroughbred", "riding horse"}, {"slender horse"}, {"steed"}}},
      {"pony", {{"pony"}, {"small horse"}, {"horse"}}},
      {"donkey", {{"donkey", "burro"}, {"long-eared equine"}, {}}},
      {"plains_zebra", {{"zebra", "plains zebra"}, {"striped equine"}, {}}},
      // bovids
      {"cow", {{"cow", "dairy cow", "holstein cow"}, {"black and white cow"}, {"bovine"}}},
      {"american_bison",
       {{"bison", "american bison", "buffalo"}, {"shaggy bison", "large bovine"}, {"bovine"}}},
      {"water_buffalo", {{"water buffalo", "buffalo"}, {"large bovine"}, {"bovine"}}},
      {"goat", {{"goat", "domestic goat"}, {"farm goat"}, {}}},
      {"sheep", {{"sheep", "domestic sheep"}, {"woolly sheep"}, {}}},
      {"impala", {{"impala"}, {"slender antelope", "african antelope"}, {"antelope"}}},
      {"thomsons_gazelle", {{"gazelle", "thomson's gazelle"}, {"small antelope"}, {"antelope"}}},
      {"blue_wildebeest",
       {{"wildebeest", "blue wildebeest", "gnu"}, {"bearded antelope"}, {"antelope"}}},
      // cervids
      {"red_deer", {{"red deer", "stag"}, {"red stag"}, {}}},
      {"white_tailed_deer",
       {{"white-tailed deer", "whitetail", "buck"}, {"white-tailed buck"}, {}}},
      {"moose", {{"moose", "bull moose"}, {"large deer"}, {}}},
      {"reindeer", {{"reindeer", "caribou"}, {}, {}}},
      {"elk_wapiti", {{"elk", "wapiti", "bull elk"}, {"large deer"}, {}}},
      // ursids
      {"brown_bear", {{"brown bear", "grizzly bear", "grizzly"}, {"large brown bear"}, {}}},
      {"polar_bear", {{"polar bear"}, {"large white bear", "white bear"}, {}}},
      {"american_black_bear", {{"black bear", "american black bear"}, {}, {}}},
      {"giant_panda", {{"giant panda", "panda", "panda bear"}, {"black and white bear"}, {}}},
      // elephants
      {"african_bush_elephant",
       {{"african elephant", "african bush elephant", "bull elephant"}, {"huge elephant"}, {}}},
      {"asian_elephant", {{"asian elephant", "indian elephant", "bull elephant"}, {}, {}}},
      // giraffids
      {"giraffe", {{"giraffe"}, {"long-necked giraffe", "tall giraffe"}, {}}},
      {"okapi", {{"okapi"}, {"forest giraffe"}, {}}},
      // camelids
      {"dromedary",
       {{"camel", "dromedary", "dromedary camel", "arabian camel"}, {"one-humped camel"}, {}}},
      {"llama", {{"llama"}, {"woolly llama"}, {}}},
      // large herbivores
      {"hippopotamus", {{"hippopotamus", "hippo"}, {"huge hippo"}, {}}},
      {"white_rhinoceros",
       {{"white rhinoceros", "rhinoceros", "white rhino"}, {"horned rhino"}, {}}},
      // suids
      {"domestic_pig", {{"pig", "domestic pig", "hog"}, {"farm pig"}, {}}},
      {"wild_boar", {{"wild boar", "boar"}, {"wild pig", "tusked boar"}, {}}},
      // leporids
      {"european_rabbit", {{"rabbit", "european rabbit", "bunny"}, {"small rabbit"}, {}}},
      {"european_hare", {{"hare", "european hare", "brown hare"}, {"long-eared hare"}, {}}},
      // rodents
      {"capybara", {{"capybara"}, {"giant rodent", "large rodent"}, {}}},
      {"eastern_gray_squirrel",
       {{"squirrel", "gray squirrel", "grey squirrel"},
        {"bushy-tailed squirrel", "small rodent"},
        {}}},
      {"brown_rat", {{"rat", "brown rat", "norway rat"}, {"small rodent"}, {}}},
      // small carnivores
      {"raccoon", {{"raccoon"}, {"masked raccoon", "ring-tailed raccoon"}, {}}},
      {"european_badger",
       {{"badger", "european badger", "eurasian badger"}, {"striped-faced badger"}, {}}},
      {"eurasian_otter", {{"otter", "eurasian otter", "river otter"}, {}, {}}},
      {"spotted_hyena", {{"hyena", "spotted hyena"}, {"large spotted hyena"}, {}}},
      {"meerkat", {{"meerkat", "suricate"}, {"small mongoose"}, {}}},
      // others
      {"red_kangaroo",
       {{"kangaroo", "red kangaroo", "male kangaroo"}, {"large kangaroo"}, {"roo"}}},
      {"komodo_dragon", {{"komodo dragon", "komodo"}, {"giant lizard", "large lizard"}, {}}},
      {"nile_crocodile", {{"crocodile", "nile crocodile"}, {"large crocodile"}, {"croc"}}},
  };
  return table;
}

// Nouns true of every member of a family, used with "the" ("the feline", "the deer").
const std::map<std::string, std::vector<std::string>>& familyNouns() {
  static const std::map<std::string, std::vector<std::string>> table = {
      {"felid", {"cat", "feline"}},
      {"canid", {"canine"}},
      {"equid", {"equine"}},
      {"bovid", {"hoofed animal"}},
      {"cervid", {"deer"}},
      {"ursid", {"bear"}},
      {"elephantid", {"elephant", "pachyderm"}},
      {"giraffid", {"hoofed animal"}},
      {"camelid", {"camelid"}},
      {"hippopotamid", {"hippo"}},
      {"rhinocerotid", {"rhino"}},
      {"suid", {"pig", "swine"}},
      {"leporid", {"long-eared animal"}},
      {"rodent", {"rodent"}},
      {"procyonid", {"raccoon"}},
      {"mustelid", {"mustelid"}},
      {"macropodid", {"marsupial", "macropod"}},
      {"hyaenid", {"hyena"}},
      {"herpestid", {"mongoose"}},
      {"varanid", {"lizard", "monitor lizard", "reptile"}},
      {"crocodylid", {"crocodile", "reptile"}},
  };
  return table;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

bool hasWord(const std::string& text, std::string_view word) {
  size_t pos = 0;
  while ((pos = text.find(word, pos)) != std::string::npos) {
    const bool start_ok = pos == 0 || !std::isalpha(static_cast<unsigned char>(text[pos - 1]));
    const size_t end = pos + word.size();
    const bool end_ok = end >= text.size() || !std::isalpha(static_cast<unsigned char>(text[end]));
    if (start_ok && end_ok) return true;
    pos = end;
  }
  return false;
}

void addName(std::vector<Name>& names, std::string text, Gender gender) {
  for (const Name& n : names)
    if (n.text == text) return;
  names.push_back({std::move(text), gender});
}

// People. The build decides the nouns; "a person" and "someone" fit everyone. Gendered nouns
// carry gendered pronouns ("a man ... his"), neutral ones take "their" as HumanML3D does.
SpeciesNames humanNames(const Species& species) {
  struct Build {
    std::vector<std::string> nouns;
    Gender gender;
  };
  static const std::map<std::string, Build> builds = {
      {"human_adult_man", {{"man", "adult man", "guy"}, Gender::kMale}},
      {"human_adult_woman", {{"woman", "adult woman", "lady"}, Gender::kFemale}},
      {"human_child_8y", {{"child", "kid", "young child", "youngster"}, Gender::kNeutralPerson}},
      {"human_toddler_2y",
       {{"toddler", "small child", "little kid", "very young child"}, Gender::kNeutralPerson}},
      {"human_tall_adult", {{"tall person", "tall adult", "tall figure"}, Gender::kNeutralPerson}},
      {"human_heavy_adult",
       {{"heavyset person", "heavy person", "heavily built adult", "stout person"},
        Gender::kNeutralPerson}},
  };
  SpeciesNames out;
  std::vector<std::string> nouns;
  Gender gender = Gender::kNeutralPerson;
  if (const auto it = builds.find(species.id); it != builds.end()) {
    nouns = it->second.nouns;
    gender = it->second.gender;
  } else {
    // An unknown build: its display name if it reads as a noun ("adult man"), with pronouns
    // from the words it contains.
    const std::string noun = cleanDisplayName(species.display_name);
    if (!noun.empty() && noun != "human" && noun != "person") nouns.push_back(noun);
    if (hasWord(noun, "man") || hasWord(noun, "boy") || hasWord(noun, "male"))
      gender = Gender::kMale;
    if (hasWord(noun, "woman") || hasWord(noun, "girl") || hasWord(noun, "female") ||
        hasWord(noun, "lady"))
      gender = Gender::kFemale;
  }
  for (const std::string& n : nouns) {
    addName(out.first, withIndefiniteArticle(n), gender);
    addName(out.again, "the " + n, gender);
  }
  // Said of any human, whatever the build (pronouns stay neutral: "someone ... their").
  for (const char* n : {"a person", "someone", "a human", "the person", "the figure"})
    addName(out.first, n, Gender::kNeutralPerson);
  for (const char* n : {"the person", "the figure"}) addName(out.again, n, Gender::kNeutralPerson);
  if (gender == Gender::kMale) addName(out.again, "he", gender);
  if (gender == Gender::kFemale) addName(out.again, "she", gender);
  return out;
}

SpeciesNames animalNames(const Species& species) {
  SpeciesNouns nouns;
  if (const auto it = animalTable().find(species.id); it != animalTable().end()) {
    nouns = it->second;
  } else {
    std::string noun = cleanDisplayName(species.display_name);
    if (noun.empty()) noun = cleanDisplayName(species.wordnet_lemma);
    if (noun.empty()) noun = cleanDisplayName(species.id);
    if (!noun.empty()) nouns.nouns.push_back(noun);
  }
  if (const auto it = familyNouns().find(species.family); it != familyNouns().end())
    for (const std::string& f : it->second) nouns.definite.push_back(f);

  SpeciesNames out;
  const Gender g = Gender::kThing;
  // Species nouns are the common case (as in AnimalML3D's "a bear ..."), so they are listed
  // twice as "a X" to weigh the uniform pick towards them.
  for (const std::string& n : nouns.nouns) {
    addName(out.first, withIndefiniteArticle(n), g);
    addName(out.again, "the " + n, g);
  }
  for (const std::string& n : nouns.nouns) out.first.push_back({"the " + n, g});
  for (const std::string& n : nouns.descriptors) addName(out.first, withIndefiniteArticle(n), g);
  for (const std::string& n : nouns.definite) {
    addName(out.first, "the " + n, g);
    addName(out.again, "the " + n, g);
  }
  for (const char* n : {"the animal", "the creature"}) addName(out.first, n, g);
  for (const char* n : {"it", "the animal"}) addName(out.again, n, g);
  return out;
}

}  // namespace

std::string cleanDisplayName(std::string_view display_name) {
  std::string s = lower(display_name);
  // Drop parenthesised notes: "tiger (bengal, male)" -> "tiger".
  for (size_t open; (open = s.find('(')) != std::string::npos;) {
    const size_t close = s.find(')', open);
    s.erase(open, close == std::string::npos ? std::string::npos : close - open + 1);
  }
  // Keep the head before qualifiers: "domestic dog, medium", "puma / cougar", "child ~8 years".
  for (char stop : {',', '/', '~', ';'}) {
    const size_t cut = s.find(stop);
    if (cut != std::string::npos) s.erase(cut);
  }
  std::replace(s.begin(), s.end(), '_', ' ');
  // Only letters, spaces, hyphens and apostrophes survive ("thomson's gazelle").
  std::string clean;
  for (char c : s)
    if (std::isalpha(static_cast<unsigned char>(c)) || c == ' ' || c == '-' || c == '\'')
      clean += c;
  // Collapse runs of spaces.
  std::string out;
  for (char c : trim(clean))
    if (!(c == ' ' && !out.empty() && out.back() == ' ')) out += c;
  if (out == "unknown") return {};
  return out;
}

SpeciesNames speciesNames(const Species& species) {
  return species.plan == BodyPlan::kBiped || species.family == "human" ? humanNames(species)
                                                                       : animalNames(species);
}

std::string_view frontFeetWord(const Species& species) {
  static const std::vector<std::string> hoofed = {"equid", "bovid", "cervid", "giraffid", "suid"};
  static const std::vector<std::string> pawed = {"felid",    "canid",     "ursid",     "procyonid",
                                                 "mustelid", "hyaenid",   "herpestid", "rodent",
                                                 "leporid",  "macropodid"};
  if (std::find(hoofed.begin(), hoofed.end(), species.family) != hoofed.end()) return "hooves";
  if (std::find(pawed.begin(), pawed.end(), species.family) != pawed.end()) return "paws";
  return "feet";
}

bool isHerbivore(const Species& species) {
  static const std::vector<std::string> grazers = {
      "equid",        "bovid",        "cervid", "elephantid", "giraffid", "camelid",
      "hippopotamid", "rhinocerotid", "suid",   "leporid",    "rodent",   "macropodid"};
  return std::find(grazers.begin(), grazers.end(), species.family) != grazers.end();
}

bool isHeavy(const Species& species) {
  static const std::vector<std::string> heavy = {"elephantid", "hippopotamid", "rhinocerotid",
                                                 "ursid"};
  return species.mass_kg >= 400 ||
         std::find(heavy.begin(), heavy.end(), species.family) != heavy.end();
}

}  // namespace xmogen::caption
