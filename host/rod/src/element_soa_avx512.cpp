// element_soa_avx512 — the packed element kernel for this ISA (8 lanes; flags set per file in
// host/rod/CMakeLists.txt). All code is in element_soa_impl.inc
// (element kernel) and tridiag_soa_impl.inc (the factor's segments).
#define CATHLAB_SOA_NS avx512
#define CATHLAB_SOA_W 8
#include "element_soa_impl.inc"
#include "tridiag_soa_impl.inc"
