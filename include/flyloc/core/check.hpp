#pragma once
/// FLYLOC_CHECK(cond, msg): a broken invariant (a programmer error) aborts with file:line in every
/// build. Bad external input is never checked this way: it throws flyloc::InputError.
#include <cstdio>
#include <cstdlib>

#define FLYLOC_CHECK(cond, msg)                                                               \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", __FILE__, __LINE__, #cond, msg); \
      std::abort();                                                                           \
    }                                                                                         \
  } while (0)
