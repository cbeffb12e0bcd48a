// FUZZ_CHECK for the fuzz targets: a property that does not hold prints one line and aborts, which libFuzzer
// reports as a crash (and saves the input as an artifact).
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(condition, message)                                                                        \
  do {                                                                                                        \
    if (!(condition)) {                                                                                       \
      std::fprintf(stderr, "fuzz check failed at %s:%d: %s (%s)\n", __FILE__, __LINE__, #condition, message); \
      std::abort();                                                                                           \
    }                                                                                                         \
  } while (false)
