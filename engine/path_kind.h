// What a path names, for the checks before a file is read or replaced: a FIFO would block a read
// for ever, a device never ends, and replacing either (or a folder) destroys what is there.
#pragma once

#include <string>

namespace mimi {

enum class PathKind { nothing, regular_file, folder, other };

// Follows symbolic links; a path that cannot be examined counts as nothing.
PathKind path_kind(const std::string& path);

}  // namespace mimi
