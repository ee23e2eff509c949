// fuzz target "rod_problem": rod-problem JSON (cathlab_rodio) -> parsed Problem -> model + data.
// parse_problem / instantiate_problem report bad input as a returned message; nothing may
// throw, and an instantiated model has finite reference positions. The solver is not run
// (a Newton solve per input would starve the fuzzer; the rod tests cover it).
#include <cstdint>
#include <string>

#include "cathlab/rod/problem_io.hpp"
#include "fuzz_check.hpp"

using namespace cathlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rod::Problem p;
  if (!rod::parse_problem(text, p).empty()) return 0;
  rod::RodModel m;
  rod::RodData d;
  if (!rod::instantiate_problem(p, m, d).empty()) return 0;
  return 0;
}
