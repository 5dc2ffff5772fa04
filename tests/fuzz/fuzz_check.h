// FUZZ_CHECK(condition): the assertion of the link's fuzz targets. libFuzzer (and the corpus
// replay test) learn of a finding only from a crash, so a broken check prints what broke and
// where, then traps; the input that did it is kept by libFuzzer.
#pragma once

#include <cstdio>

#define FUZZ_CHECK(condition)                                                            \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #condition); \
      __builtin_trap();                                                                  \
    }                                                                                    \
  } while (false)
