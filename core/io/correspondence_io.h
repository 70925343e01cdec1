#pragma once
// Correspondence files with the line of each entry, so that a later check
// against the model (LoadSequence) can say where a bad edge was written.
#include <filesystem>
#include <vector>

#include "core/io/sequence.h"

namespace ulysse {

struct CorrespondenceLine {
  Correspondence correspondence;
  int line = 0;  // 1-based line of the entry in the file
};

// As ReadCorrespondences, keeping lines. Throws ulysse::Error.
std::vector<CorrespondenceLine> ReadCorrespondenceLines(const std::filesystem::path& path);

}  // namespace ulysse
