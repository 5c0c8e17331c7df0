/* The one translation unit of the test suite that holds the implementation:
 * tests/run_all.sh compiles it once per build variant (C99, C++, sanitizers,
 * LAPACKE) and links it into every test binary, as a user's program would
 * link its own MFT_IMPLEMENTATION file. */
#define MFT_IMPLEMENTATION
#include "mft.h"
