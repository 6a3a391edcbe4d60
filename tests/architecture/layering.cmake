# The folder graph runs one way (docs/architecture.md, "Layers"): every quoted #include of a
# source file must resolve to its own folder or to a folder earlier in MF_LAYERS. Subcommand
# sources (*_cmd.cpp) and the executables' folders are the top layer and may include any library.
# Run: cmake -DMF_SOURCE_DIR=<checkout> -P tests/architecture/layering.cmake (ctest: layering).
# Prints each violation (file, line, include, the folder it reaches) and fails when there is one.
cmake_minimum_required(VERSION 3.20)
if(NOT MF_SOURCE_DIR)
  message(FATAL_ERROR "layering: pass -DMF_SOURCE_DIR=<checkout>")
endif()

# Lowest first. An include "motionflow/<x>" resolves by its second component; "<dir>/..." to apps/<dir>.
set(MF_LAYERS
  core           # core/include/motionflow/*.hpp
  port/os        # motionflow/port/
  port/dds       # motionflow/dds/ (and the idlc-generated headers, local)
  apps/common
  apps/synth
  apps/mip
  apps/train
  apps/robots
  apps/recognize
  apps/eval
  apps/datatools
  apps/replay
  apps/controller  # motionflow/controller/
  apps/bench       # executables from here on
  apps/node
  apps/motionflow)
set(MF_TOP_FROM apps/bench)

function(layer_of_include inc out)
  set(r "")
  if(inc MATCHES "^motionflow/port/")
    set(r port/os)
  elseif(inc MATCHES "^motionflow/dds/")
    set(r port/dds)
  elseif(inc MATCHES "^motionflow/controller/")
    set(r apps/controller)
  elseif(inc MATCHES "^motionflow/[^/]+$")
    set(r core)
  elseif(inc MATCHES "^([a-z_]+)/")
    if(IS_DIRECTORY "${MF_SOURCE_DIR}/apps/${CMAKE_MATCH_1}")
      set(r apps/${CMAKE_MATCH_1})
    endif()
  endif()
  set(${out} "${r}" PARENT_SCOPE)
endfunction()

# Every folder of apps/ has its place in the order.
file(GLOB app_dirs LIST_DIRECTORIES true "${MF_SOURCE_DIR}/apps/*")
foreach(d IN LISTS app_dirs)
  if(IS_DIRECTORY "${d}")
    get_filename_component(n "${d}" NAME)
    if(NOT "apps/${n}" IN_LIST MF_LAYERS)
      message(FATAL_ERROR "layering: apps/${n} has no place in MF_LAYERS (tests/architecture/layering.cmake)")
    endif()
  endif()
endforeach()

list(FIND MF_LAYERS ${MF_TOP_FROM} top_index)
set(violations 0)
set(checked 0)
foreach(layer IN LISTS MF_LAYERS)
  list(FIND MF_LAYERS ${layer} own)
  file(GLOB_RECURSE files "${MF_SOURCE_DIR}/${layer}/*.hpp" "${MF_SOURCE_DIR}/${layer}/*.cpp" "${MF_SOURCE_DIR}/${layer}/*.h")
  foreach(f IN LISTS files)
    file(RELATIVE_PATH rel "${MF_SOURCE_DIR}" "${f}")
    get_filename_component(name "${f}" NAME)
    set(limit ${own})
    if(name MATCHES "_cmd\\.cpp$")
      set(limit ${top_index})  # a subcommand belongs to the executables' layer
    endif()
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
    math(EXPR checked "${checked} + 1")
    foreach(l IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" inc "${l}")
      layer_of_include("${inc}" target)
      if(target STREQUAL "")
        continue()  # a file of the same folder or a generated header
      endif()
      list(FIND MF_LAYERS ${target} ti)
      if(ti GREATER limit)
        message(STATUS "layering: ${rel}: #include \"${inc}\" reaches ${target}, above ${layer}")
        math(EXPR violations "${violations} + 1")
      endif()
    endforeach()
  endforeach()
endforeach()
if(checked LESS 100)
  message(FATAL_ERROR "layering: only ${checked} files found under ${MF_SOURCE_DIR}: wrong MF_SOURCE_DIR?")
endif()
if(violations GREATER 0)
  message(FATAL_ERROR "layering: ${violations} include(s) run up the folder graph")
endif()
message(STATUS "layering: ${checked} files, every include runs down the folder graph")
