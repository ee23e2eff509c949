# cathlab_rod: thin-rod finite elements (paper Sec. 4-5, App. B). Eigen + shared units only;
# no file I/O (the JSON problem loader lives in cathlab_rodio beside it).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(cathlab_rod STATIC
  src/rotation.cpp src/model.cpp src/data.cpp src/element.cpp src/assemble.cpp
  src/block_tridiag.cpp src/solver.cpp src/compliance.cpp src/reference.cpp src/element_soa_sse2.cpp)
# the packed element kernel (src/element_soa.hpp) once per ISA, chosen at run time
# (rod::set_element_kernel, CATHLAB_ROD_KERNEL). Those files include no Eigen and no library
# header, so per-file ISA flags cannot leak an AVX copy of a shared inline function into the
# rest (the reason CATHLAB_NATIVE is all-or-nothing). -Wno-psabi: 32/64-byte vector types in
# internal functions of the base-ISA file (always inlined, no ABI crossing).
set_source_files_properties(src/element_soa_sse2.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(cathlab_rod PRIVATE src/element_soa_avx2.cpp src/element_soa_avx512.cpp)
  set_source_files_properties(src/element_soa_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-Wno-psabi")
  set_source_files_properties(src/element_soa_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-Wno-psabi")
  target_compile_definitions(cathlab_rod PRIVATE CATHLAB_ROD_X86_KERNELS)
endif()
# the fuzz build instruments everything for libFuzzer + ASan; in the packed kernels (always-inlined
# pack arithmetic over stack arrays) that instrumentation took clang ~6 min and 3.4 GB per file
# (measured in CI). They are pure arithmetic on arrays the caller sized and the fuzz targets reach
# them only through the rod solver, so they are built uninstrumented there; the ASan stage (GCC)
# still checks them.
if(CATHLAB_FUZZ)
  foreach(f src/element_soa_sse2.cpp src/element_soa_avx2.cpp src/element_soa_avx512.cpp)
    get_source_file_property(opts ${f} COMPILE_OPTIONS)
    if(NOT opts)
      set(opts "")
    endif()
    set_source_files_properties(${f} PROPERTIES COMPILE_OPTIONS "${opts};-fno-sanitize=all")
  endforeach()
endif()
target_include_directories(cathlab_rod PUBLIC include PRIVATE src)
target_link_libraries(cathlab_rod PUBLIC Eigen3::Eigen cathlab_shared)
cathlab_warnings(cathlab_rod)
# the element kernel is dozens of 3x3 / 6x6 Eigen expressions in one function; past GCC's
# inlining budget each became an out-of-line call (measured: -13 % instructions, ~-10 % time per
# Newton iteration when forced inline). Private to this library's sources: layout and ABI of the
# Eigen types do not change, only where their small functions are expanded.
target_compile_definitions(cathlab_rod PRIVATE "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/problem_io.cpp)
# problem files (JSON) -> model + data; only the app and tools link this
# GLOBAL: the app (configured before this folder) prints JSON with it too
find_package(nlohmann_json 3 REQUIRED GLOBAL)
add_library(cathlab_rodio STATIC src/problem_io.cpp)
target_include_directories(cathlab_rodio PUBLIC include)
target_link_libraries(cathlab_rodio PUBLIC cathlab_rod PRIVATE nlohmann_json::nlohmann_json)
cathlab_warnings(cathlab_rodio)
endif()
