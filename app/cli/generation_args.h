// What `xmogen generate`, `edit` and `transition` share: the model bundle, the sampler's
// settings, foot cleanup, threads and writing the result (any format core/clip_export.h knows).
#pragma once

#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/cli/args.h"
#if XMOGEN_HAVE_TORCH
#include "models/xmogen_model.h"
#endif

namespace xmogen::cli {

// Value options of openModel (the bundle, the sampler, threads), for the verbs that generate
// without writing a file (eval); generationValueOptions adds --out and --fps to them. Flag
// options every generation verb accepts (--no-cleanup). Add the verb's own.
std::set<std::string> modelValueOptions(std::set<std::string> own);
std::set<std::string> generationValueOptions(std::set<std::string> own);
std::set<std::string> generationFlagOptions(std::set<std::string> own);
// Their help text, for the verbs' usage: openModel's options and --no-cleanup; --fps and
// --no-mesh (a flag the writing verbs add to their own).
extern const char kModelOptionsHelp[];
extern const char kExportOptionsHelp[];

// Every --out (repeated or comma-separated; each an extension exportClip writes, none twice) or
// UsageError; checked before any work. outputPath: exactly one.
std::vector<std::filesystem::path> outputPaths(const Args& args);
std::filesystem::path outputPath(const Args& args);

// A build without LibTorch has no models; the verbs say so (exit 1).
[[noreturn]] void throwNoModels();

#if XMOGEN_HAVE_TORCH
struct OpenedModel {
  std::shared_ptr<XMoGenModel> model;
  GenerationSettings settings;
};
// --model (default resources/models/default), --config (must match the bundle's), --threads,
// then the sampler settings over the bundle's defaults. UsageError for bad values; the model's
// refusals (missing bundle, wrong config, damaged files) propagate as runtime errors.
OpenedModel openModel(const Args& args);

// Writes the motion (atomically, through exportClip) at --fps (default 30 for .glb/.bvh), a .glb
// without its bone mesh under --no-mesh.
void writeMotion(const std::filesystem::path& out, const GeneratedMotion& motion, const Args& args);
#endif

}  // namespace xmogen::cli
