# host libraries, one folder per concern (rod, vessel, nav, render, rig, app, ...)
cathlab_add_subdirectories()
