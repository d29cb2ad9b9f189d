/* simd: how the hot vector loops are compiled.
 *
 * SPATE_HOT marks a function whose loops are the solver's hot spots: GCC on x86-64 compiles it
 * for x86-64-v4 (AVX-512), x86-64-v3 (AVX2) and the baseline (target_clones), and the loader
 * picks the clone for the machine the binary runs on, so the binaries stay portable while the
 * rest of the code is built for the baseline. Elsewhere (other compilers or architectures, or
 * with SPATE_NO_CLONES defined) it is empty and the function is built like the rest. Helpers
 * called from a SPATE_HOT function should be always_inline, so that they are compiled into
 * every clone. */
#ifndef SPATE_SIMD_H
#define SPATE_SIMD_H

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(SPATE_NO_CLONES)
#define SPATE_HOT __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define SPATE_HOT
#endif

#endif
