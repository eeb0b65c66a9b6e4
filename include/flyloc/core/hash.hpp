#pragma once
/// splitmix64's finaliser: turns seeds that differ in a few bits into unrelated ones. Every seeded
/// stream in flyloc derives its seed with it.
#include <cstdint>
#include <string_view>

namespace flyloc {

constexpr std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// FNV-1a of a name: a stable seed component for a string (a case's or a family's name).
constexpr std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : s) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

}  // namespace flyloc
