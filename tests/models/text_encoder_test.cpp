#include "models/text_encoder.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include <unistd.h>

#include <catch2/catch.hpp>

#include "core/dataset.h"
#include "core/zoo_dataset.h"
#include "models/text_pretrain.h"
#include "models/torchscript_text_tower.h"

using namespace xmogen;

namespace {

// A zoo shared by this binary's test processes (CTest runs each case in its own process):
// written once, atomically (writeZooDataset renames a finished folder into place), then reused.
std::filesystem::path zoo(int clips) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("xmogen_text_encoder_test_zoo_" + std::to_string(clips) + "_s3");
  if (std::filesystem::exists(dir / "meta.jsonl")) return dir;
  ZooDatasetOptions o;
  o.out = dir;
  o.clips = clips;
  o.seed = 3;
  o.jobs = 1;
  try {
    writeZooDataset(o, builtinSpecies());
  } catch (const std::runtime_error&) {
    if (!std::filesystem::exists(dir / "meta.jsonl")) throw;  // not a lost race: a real failure
  }
  return dir;
}

TextEncoderConfig tinyText() { return builtinModelConfig("tiny").text; }

double meanOf(const std::vector<double>& v, size_t begin, size_t end) {
  return std::accumulate(v.begin() + begin, v.begin() + end, 0.0) / (end - begin);
}

const std::vector<std::string> kCaptions{
    "a person walks forward and turns left", "the dog runs in a circle",
    "a horse trots, then stands still", "someone jumps three times"};

}  // namespace

TEST_CASE("text encoder: shapes of s, W and the mask, and padding does not change s", "[text]") {
  torch::manual_seed(1);
  const Tokenizer tok(Vocabulary::build(kCaptions, 1), tinyText().max_words);
  TextEncoder enc(tinyText(), tok.vocabulary().size());
  enc->eval();
  torch::NoGradGuard no_grad;
  const TokenizedBatch tight = tok.encodeBatch(kCaptions);
  const TokenizedBatch loose = tok.encodeBatch(kCaptions, tinyText().max_words);
  const int64_t d = tinyText().width;
  const TextFeatures a = enc->forward(tight.ids, tight.padding);
  const TextFeatures b = enc->forward(loose.ids, loose.padding);
  const int64_t longest = tight.ids.size(1);
  CHECK(longest == 7);
  CHECK(a.sentence.sizes() == torch::IntArrayRef({4, d}));
  CHECK(a.words.sizes() == torch::IntArrayRef({4, longest, d}));
  CHECK(a.padding.sizes() == torch::IntArrayRef({4, longest}));
  CHECK(b.words.sizes() == torch::IntArrayRef({4, tinyText().max_words, d}));
  CHECK((a.sentence - b.sentence).abs().max().item<double>() < 1e-5);
  CHECK((a.words - b.words.slice(1, 0, longest)).abs().max().item<double>() < 1e-5);
  CHECK(b.words.masked_select(b.padding.unsqueeze(-1)).abs().max().item<double>() == 0.0);
  // A caption alone gives the same s as in a padded batch.
  const TokenizedBatch one = tok.encodeBatch({kCaptions[1]});
  CHECK(
      (enc->forward(one.ids, one.padding).sentence[0] - a.sentence[1]).abs().max().item<double>() <
      1e-5);
  // Different captions give different sentence features.
  CHECK((a.sentence[0] - a.sentence[1]).abs().max().item<double>() > 1e-3);

  // The tower wrapper is the same computation.
  const TransformerTextTower tower(tok, enc);
  CHECK(tower.width() == d);
  CHECK((tower.encode(kCaptions).sentence - a.sentence).abs().max().item<double>() < 1e-6);

  // Refusals name what was expected.
  CHECK_THROWS_WITH(enc->forward(torch::ones({1, tinyText().max_words + 1}, torch::kInt64),
                                 torch::zeros({1, tinyText().max_words + 1}, torch::kBool)),
                    Catch::Contains("L <= max_words"));
  CHECK_THROWS_WITH(enc->forward(tight.ids, tight.padding.slice(1, 1)),
                    Catch::Contains("bool padding mask of shape (4, 7)"));
  CHECK_THROWS_WITH(enc->forward(tight.ids + 1000, tight.padding), Catch::Contains("ids in [0"));
  CHECK_THROWS_WITH(enc->forward(tight.ids, torch::ones_like(tight.padding)),
                    Catch::Contains("at least one word"));
}

TEST_CASE("text pretraining: loss halves, retrieval beats chance, the encoder is frozen",
          "[text]") {
  const Dataset data = Dataset::open(zoo(160));
  const ModelConfig config = builtinModelConfig("tiny");
  // 250 steps of batch 16 over ~128 train clips: about 30 epochs, 5-10 s on two cores.
  const TextPretrainResult r = pretrainTextEncoder(data, config, 250, 7);
  REQUIRE(r.losses.size() == 250);
  // Means over several steps: one batch's loss depends on which clips it drew.
  const double start = meanOf(r.losses, 0, 10), end = meanOf(r.losses, 230, 250);
  INFO("loss " << start << " -> " << end << ", " << r.seconds_per_step << " s/step, vocabulary "
               << r.tokenizer.vocabulary().size());
  CHECK(end < 0.5 * start);

  const MotionTextSet train = loadMotionTextSet(data, "train", data.readStats());
  const RetrievalScore top5 = textToMotionRetrieval(r.model, r.tokenizer, train, 32, 5, 11);
  INFO("top-5 " << top5.top_k_accuracy << " over " << top5.queries << " queries, chance "
                << top5.chance);
  CHECK(top5.batch_size == 32);
  CHECK(top5.queries >= 96);
  CHECK(top5.top_k_accuracy > 3 * top5.chance);

  for (const torch::Tensor& p : r.model->parameters()) CHECK_FALSE(p.requires_grad());
  CHECK_FALSE(r.model->text_->is_training());
  const TransformerTextTower tower = textTowerOf(r);
  const TextFeatures f = tower.encode({"a dog walks forward"});
  CHECK(f.sentence.sizes() == torch::IntArrayRef({1, config.text.width}));
  CHECK_FALSE(f.sentence.requires_grad());
}

TEST_CASE("text pretraining: the same seed gives the same losses and weights", "[text]") {
  const Dataset data = Dataset::open(zoo(160));
  const ModelConfig config = builtinModelConfig("tiny");
  TextPretrainOptions o;
  o.batch = 8;
  const TextPretrainResult a = pretrainTextEncoder(data, config, 6, 21, o);
  const TextPretrainResult b = pretrainTextEncoder(data, config, 6, 21, o);
  const TextPretrainResult c = pretrainTextEncoder(data, config, 6, 22, o);
  CHECK(a.losses == b.losses);
  CHECK(a.losses != c.losses);
  const auto pa = a.model->parameters(), pb = b.model->parameters();
  REQUIRE(pa.size() == pb.size());
  for (size_t i = 0; i < pa.size(); ++i) CHECK(torch::equal(pa[i], pb[i]));
  CHECK(a.tokenizer.vocabulary().toJson() == b.tokenizer.vocabulary().toJson());
  // Early stop through the callback.
  o.on_step = [](int step, double) { return step < 3; };
  CHECK(pretrainTextEncoder(data, config, 6, 21, o).losses.size() == 3);
  CHECK_THROWS_AS(pretrainTextEncoder(data, config, 0, 21), std::invalid_argument);
}

namespace {

// Runs tests/tools/make_text_tower.py with the first Python that has torch; false when none
// does (the caller skips with a warning).
bool makeTower(const std::filesystem::path& out, int64_t vocab, int width, bool bad) {
  const auto script =
      std::filesystem::path(__FILE__).parent_path().parent_path() / "tools" / "make_text_tower.py";
  // Debian's interpreter first: python3-torch installs into its dist-packages, which a pyenv or
  // venv python3 earlier on PATH does not see.
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    const std::string cmd = std::string(python) + " '" + script.string() + "' '" + out.string() +
                            "' --vocab " + std::to_string(vocab) + " --width " +
                            std::to_string(width) + (bad ? " --bad" : "") + " 2>/dev/null";
    if (std::system(cmd.c_str()) == 0 && std::filesystem::exists(out)) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("TorchScript text tower: a scripted module behind the same interface", "[text]") {
  const Tokenizer tok(Vocabulary::build(kCaptions, 1), tinyText().max_words);
  const auto dir =
      std::filesystem::temp_directory_path() / ("xmogen_text_tower_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto good = dir / "tower.pt", bad = dir / "bad.pt";
  if (!makeTower(good, tok.vocabulary().size(), 8, false) ||
      !makeTower(bad, tok.vocabulary().size(), 8, true)) {
    WARN(
        "SKIPPED: no python3 with torch to write the TorchScript fixture "
        "(apt-get install python3-torch)");
    std::filesystem::remove_all(dir);
    return;
  }
  const TorchScriptTextTower tower(good, tok);
  CHECK(tower.width() == 8);
  const TextFeatures a = tower.encode(kCaptions);
  CHECK(a.sentence.sizes() == torch::IntArrayRef({4, 8}));
  CHECK(a.words.sizes() == torch::IntArrayRef({4, 7, 8}));
  CHECK(a.padding.sizes() == torch::IntArrayRef({4, 7}));
  CHECK(a.words.masked_select(a.padding.unsqueeze(-1)).abs().max().item<double>() == 0.0);
  // The fixture's s is the mean of W over real words: the mask reached the module correctly.
  const torch::Tensor keep = (~a.padding).unsqueeze(-1).to(torch::kFloat32);
  const torch::Tensor mean = (a.words * keep).sum(1) / keep.sum(1);
  CHECK((mean - a.sentence).abs().max().item<double>() < 1e-5);
  // And padding a caption alone does not change its s.
  CHECK((tower.encode({kCaptions[2]}).sentence[0] - a.sentence[2]).abs().max().item<double>() <
        1e-5);
  CHECK_THROWS_WITH(tower.encode({"ok", ""}), Catch::Contains("caption 1"));

  CHECK_THROWS_WITH(TorchScriptTextTower(bad, tok),
                    Catch::Contains("bad.pt") && Catch::Contains("expected forward(ids"));
  CHECK_THROWS_WITH(TorchScriptTextTower(dir / "missing.pt", tok),
                    Catch::Contains("no such TorchScript file"));
  const auto junk = dir / "junk.pt";
  { std::ofstream(junk) << "not a zip archive"; }
  CHECK_THROWS_WITH(TorchScriptTextTower(junk, tok), Catch::Contains("not a loadable TorchScript"));
  std::filesystem::remove_all(dir);
}
