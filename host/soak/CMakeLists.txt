# cathlab_soak: long runs of the app (cathlab_session headless) against the simulated rig at its highest
# rate with fault injection (drops, bit flips, stalls, garbage, unplugs),
# and unplug / replug cycles. Prints nothing; the `cathlab soak` command reports.
if(TARGET cathlab_rig AND TARGET cathlab_nav AND TARGET cathlab_session)
  add_library(cathlab_soak STATIC src/app_soak.cpp src/wire_soak.cpp src/rss.cpp)
  target_include_directories(cathlab_soak PUBLIC include)
  target_link_libraries(cathlab_soak PUBLIC cathlab_rig cathlab_nav cathlab_vessel cathlab_session cathlab_stats)
  cathlab_warnings(cathlab_soak)
endif()
