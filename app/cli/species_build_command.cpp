// xmogen species build: measurements.csv -> resources/species.json.
#include <iostream>

#include "app/cli/args.h"
#include "app/cli/commands.h"
#include "core/species_builder.h"
#include "core/species_table.h"

namespace xmogen::cli {

namespace {

constexpr char kUsage[] =
    "usage: xmogen species build --csv FILE --out FILE\n"
    "\n"
    "Builds the species table (bone lengths, gait parameters) from a measurements CSV in the\n"
    "format of ../shared/species/measurements.csv and writes it atomically as JSON.\n"
    "\n"
    "  --csv FILE   measurements CSV\n"
    "  --out FILE   species JSON to write (e.g. resources/species.json)\n";

int run(const std::vector<std::string>& argv) {
  const Args args(argv, {"csv", "out"}, {});
  if (!args.positionals().empty())
    throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const SpeciesTable table(buildSpeciesFromCsv(args.get("csv")));
  table.save(args.get("out"));
  int bipeds = 0;
  for (const Species& s : table.all()) bipeds += s.plan == BodyPlan::kBiped;
  std::cout << "wrote " << args.get("out") << ": " << table.size() << " species (" << bipeds
            << " biped, " << table.size() - bipeds << " quadruped)\n";
  return 0;
}

}  // namespace

const Command kSpeciesBuildCommand{"species", "build", "build the species table from a CSV", kUsage,
                                   run};

}  // namespace xmogen::cli
