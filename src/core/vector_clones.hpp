#pragma once
// TUBEBED_VECTOR_CLONES before a function: GCC builds it once per x86-64 vector level (AVX-512,
// AVX2, baseline) and the loader picks the running CPU's. For loops that vectorize; their files
// must not fuse multiply-adds (-ffp-contract=off), so that every clone gives the same numbers.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define TUBEBED_VECTOR_CLONES                                                                      \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define TUBEBED_VECTOR_CLONES
#endif
