#include "engine/path_kind.h"

#include <filesystem>
#include <system_error>

namespace mimi {

PathKind path_kind(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return PathKind::nothing;
  if (std::filesystem::is_regular_file(status)) return PathKind::regular_file;
  if (std::filesystem::is_directory(status)) return PathKind::folder;
  return PathKind::other;
}

}  // namespace mimi
