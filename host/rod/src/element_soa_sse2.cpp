// element_soa_sse2 — the packed element kernel for the build's base ISA (4 lanes = 2 SSE2 pairs, or
// whatever the target has; the AVX files set their flags per file in
// host/rod/CMakeLists.txt). All code is in element_soa_impl.inc
// (element kernel) and tridiag_soa_impl.inc (the factor's segments).
#define CATHLAB_SOA_NS sse2
#define CATHLAB_SOA_W 4
#include "element_soa_impl.inc"
#include "tridiag_soa_impl.inc"
