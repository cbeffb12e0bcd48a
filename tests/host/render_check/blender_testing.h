// Test support of host/render_check: Blender on PATH (or the tests skip, visibly) and its command line.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "common/base/error.h"
#include "host/render_check/render_check.h"

namespace lightcap::render_check::testing {

// The Blender executable, or empty when there is none on PATH.
inline std::filesystem::path BlenderOrEmpty() {
  try {
    return FindBlender("blender");
  } catch (const InputError&) {
    return {};
  }
}

// blender running render_check.py (the build's copy beside lightcap) on `job`, under a 240 s timeout, stdout
// dropped (Blender's progress), stderr kept.
inline std::string BlenderCommand(const std::filesystem::path& job) {
  return "timeout 240 " + BlenderOrEmpty().string() + " -b --factory-startup --python-exit-code 1 --python " +
         std::string(LIGHTCAP_RENDER_CHECK_PY) + " -- " + job.string() + " >/dev/null";
}

}  // namespace lightcap::render_check::testing

#define LIGHTCAP_REQUIRE_BLENDER()                                                                       \
  if (::lightcap::render_check::testing::BlenderOrEmpty().empty())                                       \
  GTEST_SKIP() << "blender is not installed (scripts/deps.sh installs Debian's blender and python3-numpy)"
