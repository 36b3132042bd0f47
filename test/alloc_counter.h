// A counting allocator for the no-allocation proofs: malloc, calloc and
// realloc are replaced for the whole test program (glibc's __libc_* do the
// work) and counted while g_counting is set. Include it in exactly one
// source file of a test program, never in a sanitizer build (ASan owns
// malloc). operator new goes through malloc in libstdc++.
#pragma once

#include <atomic>
#include <cstddef>

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void __libc_free(void *);
}

static std::atomic<bool> g_counting{false};
static std::atomic<long> g_allocs{0};

extern "C" void *malloc(size_t n) {
  if (g_counting) g_allocs++;
  return __libc_malloc(n);
}
extern "C" void *calloc(size_t a, size_t b) {
  if (g_counting) g_allocs++;
  return __libc_calloc(a, b);
}
extern "C" void *realloc(void *p, size_t n) {
  if (g_counting) g_allocs++;
  return __libc_realloc(p, n);
}
extern "C" void free(void *p) { __libc_free(p); }
