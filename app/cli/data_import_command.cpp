// xmogen data import: BVH files, HumanML3D, KIT-ML or AniMo4D -> our dataset layout.
#include <iostream>
#include <memory>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "app/cli/progress_bar.h"
#include "core/clip_normalize.h"
#include "core/dataset_import.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen data import --format bvh|humanml3d|kit|animo4d SRC --out DIR\n"
    "                          [--species NAME] [--captions FILE] [--mapping FILE.json]\n"
    "                          [--units auto|m|cm|mm|in|cmu] [--fps F] [--strict] [--force]\n"
    "\n"
    "Imports motion into a dataset folder (joints/, texts/, meta.jsonl, species.json, splits/,\n"
    "stats/) in our conventions: 25 joints, metres, y-up, facing +Z, floor at 0, 20 fps.\n"
    "The dataset is built in DIR.partial-PID and renamed to DIR at the end.\n"
    "\n"
    "  --format F         bvh: SRC is a .bvh file or a folder of them (one clip each)\n"
    "                     humanml3d: SRC/new_joints/*.npy (T,22,3), texts/, train/val/test.txt\n"
    "                     kit: the same layout with KIT-ML's 21 joints in mm at 12.5 fps\n"
    "                     animo4d: SRC/new_joints/*.npy (T,30,3), texts with species#gender#...\n"
    "  --out DIR          dataset folder to create\n"
    "  --species NAME     species of every clip (id, display name or WordNet lemma); default\n"
    "                     human_adult_man for humans, the text lines' species for animo4d\n"
    "  --captions FILE    bvh: captions from a CMU index CSV (Subject, Trial, Description) or a\n"
    "                     two-column file,caption CSV/TSV\n"
    "  --mapping FILE     bvh: joint-name mapping JSON for a rig the built-in tables miss\n"
    "  --units U          source units (default auto: by format, or detected from the legs)\n"
    "  --fps F            animo4d: source frame rate, 1 to 1000 (default 30)\n"
    "  --strict           stop at the first file that cannot be imported\n"
    "  --force            replace DIR if it exists\n"
    "\n"
    "Files that cannot be imported are listed with the reason and skipped; the exit code is 1\n"
    "only when none could be imported (or with --strict, at the first failure).\n"
    "Splits come from the source's split files when present, else 80/10/10 by a hash of the id;\n"
    "stats/ are those of the train split.\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"format", "out", "species", "captions", "mapping", "units", "fps"},
                  {"force", "strict"});
  if (args.positionals().size() != 1)
    throw UsageError(args.positionals().empty()
                         ? "missing SRC (a file or folder to import)"
                         : "unexpected argument '" + args.positionals()[1] + "'");
  const std::string format = args.get("format");
  const std::filesystem::path src = args.positionals()[0];
  DatasetImportOptions opt;
  opt.out = args.get("out");
  opt.species = args.get("species", "");
  opt.captions = args.get("captions", "");
  opt.mapping = args.get("mapping", "");
  opt.units = args.get("units", "auto");
  if (double metres = 0; opt.units != "auto" && !parseLengthUnit(opt.units, &metres))
    throw UsageError("--units expects auto, m, cm, mm, in or cmu, got '" + opt.units + "'");
  opt.source_fps = args.getDouble("fps", 0);
  opt.strict = args.has("strict");
  opt.force = args.has("force");
  if (args.has("fps") && !(opt.source_fps >= kMinSourceFps && opt.source_fps <= kMaxSourceFps))
    throw UsageError("--fps must be a source frame rate from 1 to 1000, got '" + args.get("fps") +
                     "'");
  if ((!opt.captions.empty() || !opt.mapping.empty()) && format != "bvh")
    throw UsageError("--captions and --mapping apply to --format bvh only");
  if (args.has("fps") && format != "animo4d")
    throw UsageError("--fps applies to --format animo4d only (other formats say their rate)");

  DatasetImportSummary (*importer)(const std::filesystem::path&, const DatasetImportOptions&);
  if (format == "bvh")
    importer = importBvhDataset;
  else if (format == "humanml3d")
    importer = importHumanMl3dDataset;
  else if (format == "kit")
    importer = importKitDataset;
  else if (format == "animo4d")
    importer = importAnimoDataset;
  else
    throw UsageError("--format '" + format + "': expected bvh, humanml3d, kit or animo4d");

  std::unique_ptr<ProgressBar> bar;
  opt.progress = [&bar](int done, int total) {
    if (!bar) bar = std::make_unique<ProgressBar>("import", total);
    bar->update(done);
  };
  const DatasetImportSummary s = importer(src, opt);
  if (bar) bar->finish();
  for (const std::string& skip : s.skipped) std::cerr << "skipped " << skip << "\n";
  for (const std::string& w : s.warnings) std::cerr << "warning: " << w << "\n";
  std::cout << "wrote " << opt.out.string() << ": " << s.imported << " clips, " << s.frames
            << " frames (" << s.frames / 20.0 << " s), " << s.skipped.size() << " skipped\n"
            << "splits: train " << s.split_sizes[0] << ", val " << s.split_sizes[1] << ", test "
            << s.split_sizes[2] << "\nspecies:";
  for (const std::string& id : s.species) std::cout << " " << id;
  std::cout << "\n";
  return 0;
}

}  // namespace

// extern: commands.h (the lead wires verbs) may not declare it yet, and a const would be internal.
extern const Command kDataImportCommand{
    "data", "import", "import BVH, HumanML3D, KIT-ML or AniMo4D motion as a dataset", kUsage, run};

}  // namespace xmogen::cli
