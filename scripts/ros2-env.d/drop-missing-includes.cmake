# Given to CMake as CMAKE_PROJECT_INCLUDE by scripts/ros2-env when it builds msgs/ against ROS 2's
# PyPI wheels. The wheels' exported `*__rosidl_generator_py` targets list include directories of
# the machine that built them (/opt/python/cp311-cp311/include/python3.11, its numpy), and CMake
# refuses an imported target whose INTERFACE_INCLUDE_DIRECTORIES names a missing path. At the end
# of configuring (after rosidl_generate_interfaces has found every package) this drops the
# missing absolute paths from every imported target. It changes nothing on a normal ROS install.
cmake_minimum_required(VERSION 3.21)  # cmake_language(DEFER), directory property IMPORTED_TARGETS

if(NOT COMMAND ros2_env_drop_missing_includes)
  function(ros2_env_drop_missing_includes)
    get_property(targets DIRECTORY "${CMAKE_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
    foreach(target IN LISTS targets)
      get_target_property(dirs "${target}" INTERFACE_INCLUDE_DIRECTORIES)
      if(NOT dirs)
        continue()
      endif()
      set(kept "")
      set(dropped "")
      foreach(dir IN LISTS dirs)
        # Keep generator expressions and relative entries: only a plain absolute path can be
        # checked here.
        if(dir MATCHES "^\\$<" OR NOT IS_ABSOLUTE "${dir}" OR EXISTS "${dir}")
          list(APPEND kept "${dir}")
        else()
          list(APPEND dropped "${dir}")
        endif()
      endforeach()
      if(dropped)
        set_property(TARGET "${target}" PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${kept}")
        message(VERBOSE "ros2-env: ${target}: dropped missing include dirs ${dropped}")
      endif()
    endforeach()
  endfunction()
endif()

# CMAKE_PROJECT_INCLUDE runs after every project() call; defer once, to the end of the top level.
get_property(_ros2_env_deferred GLOBAL PROPERTY ROS2_ENV_DEFERRED)
if(NOT _ros2_env_deferred)
  set_property(GLOBAL PROPERTY ROS2_ENV_DEFERRED TRUE)
  cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL ros2_env_drop_missing_includes)
endif()
