# cathlab_soak: long runs of the host path — the simulated rig at its highest rate with fault
# injection, through the link and the tracker into the navigation engine (the app's loop, headless),
# and unplug / replug cycles. Prints nothing; the `cathlab soak` command reports.
if(TARGET cathlab_rig AND TARGET cathlab_nav)
  add_library(cathlab_soak STATIC src/soak.cpp src/rss.cpp)
  target_include_directories(cathlab_soak PUBLIC include)
  target_link_libraries(cathlab_soak PUBLIC cathlab_rig cathlab_nav cathlab_vessel)
  cathlab_warnings(cathlab_soak)
endif()
