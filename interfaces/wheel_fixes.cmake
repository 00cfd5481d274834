# The PyPI rosidl wheels were built in a manylinux container, and their CMake exports name
# its Python and numpy include folders (/opt/python/cp311-cp311/include/python3.11 and
# .../site-packages/numpy/_core/include), which do not exist here. Included after
# rosidl_generate_interfaces, this points every imported target that names a missing
# folder at this Python's and this numpy's own.
function(dh_robot_sim_fix_wheel_include_directories)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  get_property(targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(folders ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT folders)
      continue()
    endif()
    set(fixed "")
    foreach(folder IN LISTS folders)
      if(folder MATCHES "^/opt/python/.*/numpy/" AND NOT EXISTS "${folder}")
        list(APPEND fixed ${Python3_NumPy_INCLUDE_DIRS})
      elseif(folder MATCHES "^/opt/python/" AND NOT EXISTS "${folder}")
        list(APPEND fixed ${Python3_INCLUDE_DIRS})
      else()
        list(APPEND fixed "${folder}")
      endif()
    endforeach()
    list(REMOVE_DUPLICATES fixed)
    set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${fixed}")
  endforeach()
endfunction()

dh_robot_sim_fix_wheel_include_directories()
