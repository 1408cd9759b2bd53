// qrecover's version. CMake checks at configure time that these match project(VERSION).
#pragma once

#define QRECOVER_VERSION_MAJOR 0
#define QRECOVER_VERSION_MINOR 1
#define QRECOVER_VERSION_PATCH 0
#define QRECOVER_VERSION_STRING "0.1.0"

namespace qrecover {
inline constexpr int version_major = QRECOVER_VERSION_MAJOR;
inline constexpr int version_minor = QRECOVER_VERSION_MINOR;
inline constexpr int version_patch = QRECOVER_VERSION_PATCH;
inline constexpr const char* version_string = QRECOVER_VERSION_STRING;
}  // namespace qrecover
