# nanopb code generation at build time (never committed).
# Debian's generator runs on Debian's python (/usr/bin/python3 has python3-protobuf);
# a python3 earlier on PATH (pyenv, venv) usually lacks it, so it is named explicitly.
find_program(CATHLAB_NANOPB_GENERATOR nanopb_generator.py PATHS /usr/bin REQUIRED)
find_program(CATHLAB_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

# cathlab_nanopb_generate(OUT_SRCS OUT_DIR proto_file...): writes <name>.pb.c/.pb.h into OUT_DIR
function(cathlab_nanopb_generate out_srcs out_dir)
  set(srcs)
  foreach(proto ${ARGN})
    get_filename_component(name ${proto} NAME_WE)
    get_filename_component(dir ${proto} DIRECTORY)
    set(c ${out_dir}/${name}.pb.c)
    set(h ${out_dir}/${name}.pb.h)
    add_custom_command(
      OUTPUT ${c} ${h}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND ${CATHLAB_DEBIAN_PYTHON} ${CATHLAB_NANOPB_GENERATOR} -q -I ${dir} -D ${out_dir} ${proto}
      DEPENDS ${proto} ${dir}/${name}.options
      COMMENT "nanopb: generating ${name}.pb.c/.pb.h"
      VERBATIM)
    list(APPEND srcs ${c})
  endforeach()
  set(${out_srcs} ${srcs} PARENT_SCOPE)
endfunction()
