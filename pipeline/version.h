#pragma once

namespace proca {
// Set by CMake from project(VERSION).
const char* Version();
}  // namespace proca
