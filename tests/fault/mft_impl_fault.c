/* mft_impl_fault.c - the implementation on the counting allocator of
 * tests/fault/fault_alloc.h, as a user embedding mft.h with their own
 * MFT_MALLOC / MFT_FREE writes it: the ASan + UBSan variant of
 * tests/run_all.sh, linked into the sanitizer tests, the fuzz targets and
 * tests/fault/fault_inject.c. */
#include "tests/fault/fault_alloc.h"
#include <stdlib.h>

long fi_null_ctx = 0;

void *fi_malloc(size_t sz, void *ctx)
{
    fi_ctx *c = (fi_ctx *)ctx;
    void *p;
    if (!c) { ++fi_null_ctx; return malloc(sz); }
    if (++c->count == c->fail_at) { c->failed = 1; return NULL; }
    p = malloc(sz);
    if (p) ++c->live;
    return p;
}

void fi_free(void *p, void *ctx)
{
    fi_ctx *c = (fi_ctx *)ctx;
    if (!p) return;
    if (c) --c->live;
    free(p);
}

#define MFT_MALLOC(sz, ctx) fi_malloc((sz), (ctx))
#define MFT_FREE(p, ctx) fi_free((p), (ctx))
#define MFT_IMPLEMENTATION
#include "mft.h"
