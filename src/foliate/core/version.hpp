#pragma once

namespace foliate {
/// The tool version ("0.1.0").
const char* version();
/// The git commit the library was configured from, or "unknown".
const char* git_commit();
}  // namespace foliate
