// data merge: prefixed ids, merged species tables, species-level held-out split, fresh stats;
// BVH caption indexes; the shared dataset writer's hash split.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <catch2/catch.hpp>

#include "core/atomic_file.h"
#include "core/clip_io.h"
#include "core/dataset.h"
#include "core/dataset_import.h"
#include "core/dataset_merge.h"
#include "core/dataset_writer.h"
#include "core/zoo.h"

namespace fs = std::filesystem;
using namespace xmogen;

namespace {

// A small dataset of zoo clips of the given species (ids c0, c1, ...), every clip in `split`
// except the first, which is always train.
fs::path makeDataset(const std::string& name, const std::vector<std::string>& species,
                     int clips_per_species, SplitIndex split, const std::string& id_prefix = "c") {
  const fs::path dir = fs::temp_directory_path() / "xmogen_merge_test" / name;
  fs::remove_all(dir);
  DatasetWriter w(dir, true);
  std::vector<Species> used;
  int n = 0;
  for (const std::string& id : species) {
    const Species& s = builtinSpecies().at(id);
    used.push_back(s);
    for (int k = 0; k < clips_per_species; ++k, ++n) {
      const ZooClip z = makeZooClip(s, 7, static_cast<uint64_t>(n));
      const std::string cid = id_prefix + std::to_string(n);
      w.addClip(cid, z.motion, {{z.captions.at(0), 0, 0}},
                "{\"id\":\"" + cid + "\",\"species\":\"" + id +
                    "\",\"source\":\"zoo\",\"frames\":" + std::to_string(z.motion.frames) +
                    ",\"fps\":20}",
                n == 0 ? kTrainSplit : split);
    }
  }
  w.commit(SpeciesTable(used));
  return dir;
}

}  // namespace

TEST_CASE("merge: ids prefixed, species merged, K species held out, fresh stats", "[merge]") {
  const fs::path a = makeDataset("alpha", {"human_adult_man", "tiger"}, 3, kTrainSplit);
  const fs::path b = makeDataset("beta", {"tiger", "dog_labrador", "okapi"}, 2, kValSplit);
  const fs::path out = fs::temp_directory_path() / "xmogen_merge_test" / "merged";
  DatasetMergeOptions opt;
  opt.inputs = {a, b};
  opt.out = out;
  opt.unseen = 2;
  opt.seed = 5;
  opt.force = true;
  const DatasetMergeSummary s = mergeDatasets(opt);
  CHECK(s.clips == 12);
  REQUIRE(s.unseen.size() == 2);
  CHECK(std::find(s.unseen.begin(), s.unseen.end(), "human_adult_man") == s.unseen.end());

  const Dataset d = Dataset::open(out);
  CHECK(d.clips().size() == 12);
  CHECK(d.species().size() == 4);
  std::set<std::string> ids;
  std::map<std::string, std::string> species_of;
  for (const ClipMeta& m : d.clips()) {
    ids.insert(m.id);
    species_of[m.id] = m.species;
    CHECK((m.id.rfind("alpha_", 0) == 0 || m.id.rfind("beta_", 0) == 0));
  }
  CHECK(ids.size() == 12);
  CHECK(ids.count("alpha_c0"));
  CHECK(ids.count("beta_c0"));
  // Held-out species wholly in test_unseen, nothing else there.
  const std::set<std::string> unseen(s.unseen.begin(), s.unseen.end());
  for (const std::string& id : d.split("test_unseen")) CHECK(unseen.count(species_of[id]));
  for (const char* split : {"train", "val", "test"})
    for (const std::string& id : d.split(split)) CHECK_FALSE(unseen.count(species_of[id]));
  size_t total = 0;
  for (const char* split : kSplitNames) total += d.split(split).size();
  CHECK(total == 12);
  // Seen clips keep their source split.
  if (!unseen.count("dog_labrador")) {
    const auto& val = d.split("val");
    CHECK(std::find(val.begin(), val.end(), "beta_c3") != val.end());  // beta's second dog
  }
  CHECK(d.readCaptions("beta_c0").size() == 1);
  CHECK(d.readClip("alpha_c1").frames > 0);
  CHECK(d.readStats().std[10] > 0);

  // Deterministic for a seed; another seed may choose differently but always 2 of the 3.
  opt.out = out.string() + "_again";
  CHECK(mergeDatasets(opt).unseen == s.unseen);
  CHECK(chooseUnseenSpecies({"c", "a", "b"}, 2, 1).size() == 2);
  CHECK(chooseUnseenSpecies({"c", "a", "b"}, 9, 1) == std::vector<std::string>{"a", "b", "c"});
}

TEST_CASE("merge: refuses conflicting body plans and too many unseen species", "[merge]") {
  const fs::path a = makeDataset("one", {"tiger"}, 2, kTrainSplit);
  const fs::path b = makeDataset("two", {"tiger"}, 2, kTrainSplit);
  // Rewrite b's tiger as a biped.
  std::string js = readFile(b / "species.json");
  const size_t at = js.find("\"quadruped\"");
  REQUIRE(at != std::string::npos);
  js.replace(at, 11, "\"biped\"");
  writeFileAtomically(b / "species.json", js);
  DatasetMergeOptions opt;
  opt.inputs = {a, b};
  opt.out = fs::temp_directory_path() / "xmogen_merge_test" / "conflict";
  opt.force = true;
  CHECK_THROWS_WITH(mergeDatasets(opt), Catch::Contains("tiger") && Catch::Contains("body plan"));
  opt.inputs = {a};
  opt.unseen = 2;
  CHECK_THROWS_WITH(mergeDatasets(opt), Catch::Contains("--unseen 2"));
  CHECK_FALSE(fs::exists(opt.out));
}

TEST_CASE("merge: the same bones are kept from the first dataset with a warning", "[merge]") {
  const fs::path a = makeDataset("first", {"okapi", "tiger"}, 1, kTrainSplit);
  const fs::path b = makeDataset("second", {"okapi"}, 2, kTrainSplit);
  std::string js = readFile(b / "species.json");
  const size_t at = js.find("\"bones_m\"");
  REQUIRE(at != std::string::npos);
  const size_t num = js.find_first_of("0123456789", at);
  js.insert(num, "1");  // a longer first bone
  writeFileAtomically(b / "species.json", js);
  DatasetMergeOptions opt;
  opt.inputs = {a, b};
  opt.out = fs::temp_directory_path() / "xmogen_merge_test" / "bones";
  opt.force = true;
  const DatasetMergeSummary s = mergeDatasets(opt);
  REQUIRE(s.warnings.size() == 1);
  CHECK_THAT(s.warnings[0], Catch::Contains("okapi"));
  const Dataset d = Dataset::open(opt.out);
  CHECK(d.species().at("okapi").bones == Dataset::open(a).species().at("okapi").bones);
}

TEST_CASE("dataset writer: hash split is stable and about 80/10/10", "[dataset]") {
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 2000; ++i) ++counts[hashSplit("clip" + std::to_string(i))];
  CHECK(counts[0] > 1500);
  CHECK(counts[0] < 1700);
  CHECK(counts[1] > 130);
  CHECK(counts[2] > 130);
  CHECK(hashSplit("01_01") == hashSplit(std::string("01_01")));
}

TEST_CASE("import: BVH caption indexes (CMU and two-column)", "[import]") {
  const fs::path dir = fs::temp_directory_path() / "xmogen_merge_test" / "captions";
  fs::create_directories(dir);
  writeFileAtomically(dir / "cmu.csv",
                      "\"Subject\",\"Trial #\",\"Motion Description\",\"framerate\"\n"
                      "1,1,\"playground - forward jumps, turn around\",120\n"
                      "131,2,\"Start Walk Stop\",120\n");
  const CaptionIndex cmu = CaptionIndex::load(dir / "cmu.csv");
  REQUIRE(cmu.find("x/01_01.bvh"));
  CHECK(*cmu.find("01_01.bvh") == "playground - forward jumps, turn around");
  CHECK(*cmu.find("001_01.bvh") == "playground - forward jumps, turn around");
  CHECK(*cmu.find("131_02.bvh") == "Start Walk Stop");
  CHECK(cmu.find("13_102.bvh") == nullptr);
  CHECK(cmu.find("walk.bvh") == nullptr);
  writeFileAtomically(dir / "two.csv", "file,caption\nwalk.bvh,a dog walks, then sits\n");
  CHECK(*CaptionIndex::load(dir / "two.csv").find("walk.bvh") == "a dog walks, then sits");
  writeFileAtomically(dir / "two.tsv", "clip\tlabel\tframes\nD1_003\tdog sits\t952\n");
  CHECK(*CaptionIndex::load(dir / "two.tsv").find("D1_003.bvh") == "dog sits");
  // A subject or trial cell that is not a whole number names the line and the cell.
  for (const char* cell : {"2a", "99999999999", "-1"}) {
    INFO(cell);
    writeFileAtomically(dir / "cmu_bad.csv",
                        std::string("Subject,Trial,Description\n1,1,walk\n") + cell + ",3,run\n");
    CHECK_THROWS_WITH(
        CaptionIndex::load(dir / "cmu_bad.csv"),
        Catch::Contains("cmu_bad.csv:3") && Catch::Contains("got '" + std::string(cell) + "'"));
  }
  writeFileAtomically(dir / "bad.csv", "walk.bvh\n");
  CHECK_THROWS_WITH(CaptionIndex::load(dir / "bad.csv"),
                    Catch::Contains("bad.csv:1") && Catch::Contains("two columns"));
  // As a spreadsheet saves it: a byte-order mark, RFC 4180 quotes with "" for a quote, CRLF.
  writeFileAtomically(dir / "excel.csv",
                      "\xEF\xBB\xBF"
                      "01_01.bvh,a person jumps\r\n"
                      "\"01_02.bvh\",\"a person jumps, then turns\"\r\n"
                      "01_03.bvh,\"she says \"\"go\"\" and runs\"\r\n"
                      "\"01_04.bvh\",a dog walks, then sits\r\n");
  const CaptionIndex excel = CaptionIndex::load(dir / "excel.csv");
  REQUIRE(excel.find("01_01.bvh"));
  CHECK(*excel.find("01_01.bvh") == "a person jumps");
  REQUIRE(excel.find("01_02.bvh"));
  CHECK(*excel.find("01_02.bvh") == "a person jumps, then turns");
  REQUIRE(excel.find("01_03.bvh"));
  CHECK(*excel.find("01_03.bvh") == "she says \"go\" and runs");
  REQUIRE(excel.find("01_04.bvh"));
  CHECK(*excel.find("01_04.bvh") == "a dog walks, then sits");
  // A CMU index saved with a byte-order mark is still one.
  writeFileAtomically(dir / "cmu_bom.csv", "\xEF\xBB\xBFSubject,Trial,Description\n2,1,walk\n");
  REQUIRE(CaptionIndex::load(dir / "cmu_bom.csv").find("02_01.bvh"));
  writeFileAtomically(dir / "open.csv", "\"walk.bvh,a dog walks\n");
  CHECK_THROWS_WITH(CaptionIndex::load(dir / "open.csv"),
                    Catch::Contains("open.csv:1") && Catch::Contains("not closed"));
}

TEST_CASE("dataset writer: an id is one clip, and a clip has at least 2 frames", "[dataset]") {
  const fs::path out = fs::temp_directory_path() / "xmogen_merge_test" / "writer_ids";
  fs::remove_all(out);
  const Species& tiger = builtinSpecies().at("tiger");
  const ZooClip z = makeZooClip(tiger, 1, 0);
  const auto meta = [&](const std::string& id) {
    return "{\"id\":\"" + id + "\",\"species\":\"tiger\",\"source\":\"zoo\",\"frames\":" +
           std::to_string(z.motion.frames) + ",\"fps\":20}";
  };
  DatasetWriter w(out, false);
  CHECK(w.unusedId("walk_1") == "walk_1");
  w.addClip("walk_1", z.motion, {}, meta("walk_1"), kTrainSplit);
  CHECK(w.unusedId("walk_1") == "walk_1_2");
  CHECK_THROWS_WITH(w.addClip("walk_1", z.motion, {}, meta("walk_1"), kTestSplit),
                    Catch::Contains("'walk_1' is used by two clips"));
  w.addClip("walk_1_2", z.motion, {}, meta("walk_1_2"), kTrainSplit);
  CHECK(w.unusedId("walk_1") == "walk_1_3");
  CHECK(w.unusedId("walk_1_2") == "walk_1_2_2");
  CHECK_THROWS_WITH(w.addClip("one", MotionClip(1), {}, meta("one"), kTrainSplit),
                    Catch::Contains("one: 1 frame(s)") && Catch::Contains("at least 2"));
  CHECK(w.clipCount() == 2);
}

TEST_CASE("merge: a one-frame clip of an older dataset is left out with a warning naming it",
          "[merge]") {
  const fs::path a = makeDataset("short", {"tiger"}, 3, kTrainSplit);
  // As an older import could write it: clip c2 cut to one frame, its meta line saying so.
  writeClipNpy(a / "joints" / "c2.npy", MotionClip(1));
  std::string meta = readFile(a / "meta.jsonl");
  const size_t at = meta.find("\"id\":\"c2\"");
  REQUIRE(at != std::string::npos);
  const size_t frames = meta.find("\"frames\":", at);
  meta.replace(frames, meta.find_first_of(",}", frames) - frames, "\"frames\":1");
  writeFileAtomically(a / "meta.jsonl", meta);
  DatasetMergeOptions opt;
  opt.inputs = {a};
  opt.out = fs::temp_directory_path() / "xmogen_merge_test" / "short_merged";
  opt.force = true;
  const DatasetMergeSummary s = mergeDatasets(opt);
  CHECK(s.clips == 2);
  REQUIRE(s.warnings.size() == 1);
  CHECK_THAT(s.warnings[0], Catch::Contains(a.string()) && Catch::Contains("'c2'") &&
                                Catch::Contains("fewer than 2"));
}

TEST_CASE("merge: prefixed ids that meet get the next free id, not one file for two clips",
          "[merge]") {
  // Folder "p" with clips x_c0, x_c1 and folder "p_x" with c0, c1: both give "p_x_c0".
  const fs::path a = makeDataset("p", {"tiger"}, 2, kTrainSplit, "x_c");
  const fs::path b = makeDataset("p_x", {"tiger"}, 2, kTestSplit, "c");
  DatasetMergeOptions opt;
  opt.inputs = {a, b};
  opt.out = fs::temp_directory_path() / "xmogen_merge_test" / "p_merged";
  opt.force = true;
  const DatasetMergeSummary s = mergeDatasets(opt);
  CHECK(s.clips == 4);
  const Dataset d = Dataset::open(opt.out);
  std::set<std::string> ids;
  for (const ClipMeta& m : d.clips()) ids.insert(m.id);
  CHECK(ids == std::set<std::string>{"p_x_c0", "p_x_c1", "p_x_c0_2", "p_x_c1_2"});
  // b's second clip (its first is train, makeDataset's rule) keeps its split under its new id.
  CHECK(d.split("test") == std::vector<std::string>{"p_x_c1_2"});
}

TEST_CASE("dataset writer: nothing half-written, old dataset replaced only on commit",
          "[dataset]") {
  const fs::path out = fs::temp_directory_path() / "xmogen_merge_test" / "writer";
  fs::remove_all(out);
  const Species& tiger = builtinSpecies().at("tiger");
  const ZooClip z = makeZooClip(tiger, 1, 0);
  const std::string meta = "{\"id\":\"a\",\"species\":\"tiger\",\"source\":\"zoo\",\"frames\":" +
                           std::to_string(z.motion.frames) + ",\"fps\":20}";
  {
    DatasetWriter w(out, false);
    w.addClip("a", z.motion, {}, meta, kTrainSplit);
    CHECK(fs::exists(w.stagingDir() / "joints" / "a.npy"));
    CHECK_FALSE(fs::exists(out));
  }  // destroyed without commit: the staging folder goes, nothing appears at `out`
  CHECK_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    CHECK(e.path().filename().string().find("writer.partial-") == std::string::npos);
  {
    DatasetWriter w(out, false);
    CHECK_THROWS_WITH(w.commit(SpeciesTable({tiger})), Catch::Contains("no clips"));
    w.addClip("a", z.motion, {{"walks", 0, 0}}, meta, kTrainSplit);
    w.commit(SpeciesTable({tiger}));
  }
  CHECK(Dataset::open(out).clips().size() == 1);
  CHECK_THROWS_WITH(DatasetWriter(out, false), Catch::Contains("already exists"));
  {
    DatasetWriter w(out, true);
    w.addClip("b", z.motion, {}, meta.substr(0, 7) + "b" + meta.substr(8), kValSplit);
    // The old dataset stays readable until commit.
    CHECK(Dataset::open(out).clips().at(0).id == "a");
    bool from_all = false;
    w.commit(SpeciesTable({tiger}), &from_all);
    CHECK(from_all);  // no train clip: stats from every clip
  }
  const Dataset d = Dataset::open(out);
  REQUIRE(d.clips().size() == 1);
  CHECK(d.clips()[0].id == "b");
  CHECK(d.split("val") == std::vector<std::string>{"b"});
}

TEST_CASE("merge: a source's held-out clips return to test when not held out here", "[merge]") {
  const fs::path a = makeDataset("gamma", {"okapi"}, 3, kTestUnseenSplit);
  DatasetMergeOptions opt;
  opt.inputs = {a};
  opt.out = fs::temp_directory_path() / "xmogen_merge_test" / "gamma_merged";
  opt.force = true;
  const DatasetMergeSummary s = mergeDatasets(opt);
  CHECK(s.unseen.empty());
  const Dataset d = Dataset::open(opt.out);
  CHECK(d.split("test_unseen").empty());
  CHECK(d.split("test") == std::vector<std::string>{"gamma_c1", "gamma_c2"});
  CHECK(d.split("train") == std::vector<std::string>{"gamma_c0"});
}

TEST_CASE("dataset writer: a clip with a non-finite position is refused naming its id",
          "[dataset]") {
  // The last line of defence: FK of huge but float-range offsets can still overflow, and one
  // NaN in joints/ poisons stats/mean.npy and every training step.
  const fs::path out = fs::temp_directory_path() / "xmogen_merge_test" / "writer_nan";
  fs::remove_all(out);
  const Species& tiger = builtinSpecies().at("tiger");
  const ZooClip z = makeZooClip(tiger, 1, 0);
  const std::string meta = "{\"id\":\"a\",\"species\":\"tiger\",\"source\":\"zoo\",\"frames\":" +
                           std::to_string(z.motion.frames) + ",\"fps\":20}";
  DatasetWriter w(out, false);
  for (float bad : {std::nanf(""), std::numeric_limits<float>::infinity()}) {
    MotionClip clip = z.motion;
    clip.xyz[(static_cast<size_t>(3) * kNumJoints + kHead) * 3 + 1] = bad;
    CHECK_THROWS_WITH(w.addClip("walk_7", clip, {}, meta, kTrainSplit),
                      Catch::Contains("walk_7") && Catch::Contains("not all finite") &&
                          Catch::Contains("frame 3") && Catch::Contains(jointName(kHead)));
  }
  // Finite, but a root jumping by 6e38 m in a frame has no float32 velocity.
  MotionClip jumpy = z.motion;
  for (int t = 0; t < jumpy.frames; ++t)
    jumpy.xyz[static_cast<size_t>(t) * kNumJoints * 3] = t % 2 ? 3e38f : -3e38f;
  CHECK_THROWS_WITH(w.addClip("walk_7", jumpy, {}, meta, kTrainSplit),
                    Catch::Contains("walk_7: its motion features are not finite"));
  CHECK_FALSE(fs::exists(w.stagingDir() / "joints" / "walk_7.npy"));
  CHECK(w.clipCount() == 0);
  CHECK(w.unusedId("walk_7") == "walk_7");  // the refused clip took no id
  w.addClip("walk_7", z.motion, {}, meta, kTrainSplit);
  CHECK(w.clipCount() == 1);
}

TEST_CASE("dataset writer: an output that is, holds or lies inside an input is refused",
          "[dataset]") {
  const fs::path root = fs::temp_directory_path() / "xmogen_merge_test" / "overlap";
  fs::create_directories(root / "src" / "sub");
  const fs::path src = root / "src";
  for (const fs::path& out :
       {src, src / "", src / "sub", src / "new" / "ds", root, root / "src" / ".." / "src"}) {
    INFO(out.string());
    CHECK_THROWS_WITH(
        refuseOutputOverlapping(src, out, "source"),
        Catch::Contains("--out " + out.string()) && Catch::Contains("the source " + src.string()));
  }
  CHECK_NOTHROW(refuseOutputOverlapping(src, root / "src_ds", "source"));
  CHECK_NOTHROW(refuseOutputOverlapping(src, root / "sr", "source"));
  // A single file: the folder holding it is refused too.
  CHECK_THROWS(refuseOutputOverlapping(src / "a.bvh", src, "source"));
  // A symlink to the source is the source.
  fs::remove(root / "link");
  fs::create_directory_symlink(src, root / "link");
  CHECK_THROWS_WITH(refuseOutputOverlapping(src, root / "link", "source"),
                    Catch::Contains(" is the source"));
}

TEST_CASE("merge: an --out that is one of the inputs is refused and the input kept", "[merge]") {
  const fs::path a = makeDataset("self_a", {"tiger"}, 3, kTrainSplit);
  const fs::path b = makeDataset("self_b", {"okapi"}, 2, kTrainSplit);
  DatasetMergeOptions opt;
  opt.inputs = {a, b};
  opt.force = true;
  for (const fs::path& out : {b, a.parent_path()}) {
    opt.out = out;
    CHECK_THROWS_WITH(mergeDatasets(opt),
                      Catch::Contains("--out " + out.string()) && Catch::Contains("input dataset"));
    CHECK(Dataset::open(a).clips().size() == 3);
    CHECK(Dataset::open(b).clips().size() == 2);
  }
}

TEST_CASE("import: BVH captions that are not UTF-8, or a folder, are refused", "[import]") {
  const fs::path dir = fs::temp_directory_path() / "xmogen_merge_test" / "captions_utf8";
  fs::create_directories(dir);
  // Latin-1 bytes from a spreadsheet saved in the wrong encoding.
  writeFileAtomically(dir / "latin1.csv", "file,caption\nwalk.bvh,walks\nrun.bvh,na\xefve run\n");
  CHECK_THROWS_WITH(CaptionIndex::load(dir / "latin1.csv"),
                    Catch::Contains("latin1.csv:3") && Catch::Contains("not valid UTF-8") &&
                        Catch::Contains("byte 11"));
  writeFileAtomically(dir / "cmu_latin1.csv", "Subject,Trial,Description\n1,1,\xe9\xe9\n");
  CHECK_THROWS_WITH(CaptionIndex::load(dir / "cmu_latin1.csv"),
                    Catch::Contains("cmu_latin1.csv:2") && Catch::Contains("byte 5"));
  // A folder read as a file was an empty captions list.
  fs::create_directories(dir / "folder");
  CHECK_THROWS_WITH(CaptionIndex::load(dir / "folder"),
                    Catch::Contains((dir / "folder").string()) && Catch::Contains("not a file"));
  // Valid UTF-8 beyond ASCII still reads.
  writeFileAtomically(dir / "utf8.csv", "run.bvh,na\xc3\xafve run\n");
  CHECK(*CaptionIndex::load(dir / "utf8.csv").find("run.bvh") == "na\xc3\xafve run");
}
