# cathlab_fw_sim: the firmware's portable App on a simulated board (host only). The simulated rig
# (host/rig) links it, so the rig simulator runs the real device logic; it sees only this
# header, the board interface and the App.
add_library(cathlab_fw_sim STATIC sim_board.cpp)
target_include_directories(cathlab_fw_sim PUBLIC include)
target_link_libraries(cathlab_fw_sim PUBLIC cathlab_fw_logic)
cathlab_warnings(cathlab_fw_sim)
