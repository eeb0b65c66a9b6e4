#pragma once
/// splitmix64's finaliser: turns seeds that differ in a few bits into unrelated ones. Every seeded
/// stream in flyloc derives its seed with it.
#include <cstdint>

namespace flyloc {

constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace flyloc
