#pragma once
// Keys name variables in a factor graph: a symbol character and an index, as GTSAM's Symbol.
#include <cstdint>
#include <string>

namespace imgiv {

using Key = std::uint64_t;

/// A key from a character and an index: Symbol('x', 3) prints as "x3".
constexpr Key Symbol(char c, std::uint64_t index) {
  return (static_cast<Key>(static_cast<unsigned char>(c)) << 56) | (index & 0x00FFFFFFFFFFFFFFull);
}
constexpr char symbolChr(Key key) { return static_cast<char>(key >> 56); }
constexpr std::uint64_t symbolIndex(Key key) { return key & 0x00FFFFFFFFFFFFFFull; }

/// "x3" for Symbol('x', 3); the raw number for keys without a printable symbol.
std::string keyToString(Key key);

/// Shorthands X(3), L(17), ... for Symbol('x', 3), Symbol('l', 17), ...
namespace symbol_shorthand {
#define IMGIV_SYMBOL_SHORTHAND(UPPER, lower) \
  constexpr Key UPPER(std::uint64_t j) { return Symbol(lower, j); }
IMGIV_SYMBOL_SHORTHAND(A, 'a') IMGIV_SYMBOL_SHORTHAND(B, 'b') IMGIV_SYMBOL_SHORTHAND(C, 'c')
IMGIV_SYMBOL_SHORTHAND(D, 'd') IMGIV_SYMBOL_SHORTHAND(E, 'e') IMGIV_SYMBOL_SHORTHAND(F, 'f')
IMGIV_SYMBOL_SHORTHAND(G, 'g') IMGIV_SYMBOL_SHORTHAND(H, 'h') IMGIV_SYMBOL_SHORTHAND(I, 'i')
IMGIV_SYMBOL_SHORTHAND(J, 'j') IMGIV_SYMBOL_SHORTHAND(K, 'k') IMGIV_SYMBOL_SHORTHAND(L, 'l')
IMGIV_SYMBOL_SHORTHAND(M, 'm') IMGIV_SYMBOL_SHORTHAND(N, 'n') IMGIV_SYMBOL_SHORTHAND(O, 'o')
IMGIV_SYMBOL_SHORTHAND(P, 'p') IMGIV_SYMBOL_SHORTHAND(Q, 'q') IMGIV_SYMBOL_SHORTHAND(R, 'r')
IMGIV_SYMBOL_SHORTHAND(S, 's') IMGIV_SYMBOL_SHORTHAND(T, 't') IMGIV_SYMBOL_SHORTHAND(U, 'u')
IMGIV_SYMBOL_SHORTHAND(V, 'v') IMGIV_SYMBOL_SHORTHAND(W, 'w') IMGIV_SYMBOL_SHORTHAND(X, 'x')
IMGIV_SYMBOL_SHORTHAND(Y, 'y') IMGIV_SYMBOL_SHORTHAND(Z, 'z')
#undef IMGIV_SYMBOL_SHORTHAND
}  // namespace symbol_shorthand

}  // namespace imgiv
