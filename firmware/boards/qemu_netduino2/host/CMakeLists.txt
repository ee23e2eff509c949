# cathlab_fw_qemu: the bench box as a host process (qemu with the netduino2 image on a pty), for
# `cathlab rig emulate` and the qemu bench test. Plain POSIX; needs neither qemu nor the image to build.
add_library(cathlab_fw_qemu STATIC qemu_bench.cpp child_process.cpp)
target_include_directories(cathlab_fw_qemu PUBLIC include)
cathlab_warnings(cathlab_fw_qemu)
