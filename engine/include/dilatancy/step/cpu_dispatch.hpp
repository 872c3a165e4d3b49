#pragma once
// Which instruction sets the hot loops are compiled for, and which form of the pair loop runs.
//
// The hot loops are compiled for several instruction sets and picked at load time (gcc's
// function multi-versioning), so the default build runs on any x86-64 and still uses AVX-512
// or AVX2 where the machine has them. A native build (-DDILATANCY_NATIVE=ON) needs no clones.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__)
#define DILATANCY_HOT_CLONES \
  [[gnu::noinline, gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define DILATANCY_HOT_CLONES [[gnu::noinline]]
#endif

// The pair loop has a hand-transposed AVX-512 form (pair_loop_avx512.cpp), used where the CPU
// has AVX-512 (checked once at run time) unless set_pair_loop(portable) says otherwise, and an
// AVX2 form (pair_loop_avx2.cpp) under the same guard. They need gcc's target attribute and
// intrinsics, so other compilers build the portable loop only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define DILATANCY_HAVE_AVX512_LOOP 1
#else
#define DILATANCY_HAVE_AVX512_LOOP 0
#endif

namespace dilatancy {

#if DILATANCY_HAVE_AVX512_LOOP
inline bool avx512_available() {
  static const bool yes = __builtin_cpu_supports("x86-64-v4");
  return yes;
}
// Whether the CPU runs x86-64-v3 code (AVX2, FMA, BMI2): the AVX2 pair loop's target.
inline bool avx2_available() {
  static const bool yes = __builtin_cpu_supports("x86-64-v3");
  return yes;
}
#else
inline bool avx512_available() { return false; }
inline bool avx2_available() { return false; }
#endif
bool avx512_pair_loop_selected();  // simulation.cpp: available and not set_pair_loop(portable)

}  // namespace dilatancy
