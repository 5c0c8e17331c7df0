/* fault_alloc.h - the counting allocator of the fault-injection test
 * (tests/fault/fault_inject.c), a user's MFT_MALLOC / MFT_FREE.
 *
 * tests/fault/mft_impl_fault.c defines it and builds the implementation on
 * it; tests/run_all.sh compiles that file once as the ASan + UBSan variant,
 * so the sanitizer tests, the fuzz targets and the fault injection link one
 * implementation. An allocation without a context (ctx NULL: every program
 * that sets no alloc_ctx) goes straight to malloc and is counted in
 * fi_null_ctx; one with an fi_ctx is counted there, and the fail_at-th
 * returns NULL. */
#ifndef MFT_FAULT_ALLOC_H
#define MFT_FAULT_ALLOC_H
#include <stddef.h>

typedef struct fi_ctx {
    long count;   /* allocations asked with this context             */
    long fail_at; /* the allocation to fail (0 = none)                */
    long live;    /* allocated minus freed                            */
    long failed;  /* 1 once the injected failure happened             */
} fi_ctx;

extern long fi_null_ctx; /* allocations that arrived without a context */
void *fi_malloc(size_t sz, void *ctx);
void fi_free(void *p, void *ctx);
#endif
