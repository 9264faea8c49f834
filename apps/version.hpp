#pragma once
// Program version and the git commit it was built from (set by CMake).
namespace softsand::app {
const char* version_string();
const char* git_commit();
}  // namespace softsand::app
