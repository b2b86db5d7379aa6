// The species table: load/save resources/species.json with validation (rules in species.h).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/species.h"

namespace xmogen {

class SpeciesTable {
 public:
  SpeciesTable() = default;
  explicit SpeciesTable(std::vector<Species> rows);

  // Reads and validates a species.json. Throws std::runtime_error naming the file, the entry
  // and the field that is wrong, and what was expected.
  static SpeciesTable load(const std::filesystem::path& path);
  // The same rules for JSON text (a bundle manifest's table); `where` names it in messages.
  static SpeciesTable parse(const std::string& text, const std::string& where);
  // Writes atomically (temporary file + rename), and only a table that load() accepts: otherwise
  // throws the loader's message and leaves `path` as it was.
  void save(const std::filesystem::path& path) const;

  const std::vector<Species>& all() const { return rows_; }
  size_t size() const { return rows_.size(); }
  // nullptr when absent.
  const Species* find(std::string_view id) const;
  // Throws std::runtime_error listing near matches when absent.
  const Species& at(std::string_view id) const;

 private:
  std::vector<Species> rows_;
};

// Throws std::runtime_error starting with `where` when `s` breaks a rule of species.h that
// load() would refuse (rules 2-4 and rule 1 without uniqueness, which is the table's).
void validateSpecies(const Species& s, const std::string& where);

// Folder of shipped resources: $XMOGEN_RESOURCE_DIR if set, else the source tree's resources/.
std::filesystem::path resourceDir();
// resources/species.json, loaded once.
const SpeciesTable& builtinSpecies();

}  // namespace xmogen
