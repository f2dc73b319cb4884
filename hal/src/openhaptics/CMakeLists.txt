# OpenHaptics master backend. TELEOP_WITH_OPENHAPTICS (root CMakeLists.txt):
#   AUTO - build it when HD/hd.h and libHD are found (default), OFF - never, ON - require the SDK.
# Search hints: OH_SDK_BASE / OPENHAPTICS_ROOT environment variables, /opt/OpenHaptics/Developer,
# the usual system prefixes. The same source is built against the project's HD stand-in in
# tests/hal/master (TELEOP_OPENHAPTICS_SOURCES), with or without the SDK.
set(TELEOP_OPENHAPTICS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/openhaptics_master.cpp
    CACHE INTERNAL "Source of the OpenHaptics backend (built against the SDK or the stand-in)")

string(TOUPPER "${TELEOP_WITH_OPENHAPTICS}" teleop_oh_mode)
if(NOT teleop_oh_mode MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "TELEOP_WITH_OPENHAPTICS='${TELEOP_WITH_OPENHAPTICS}': allowed AUTO, ON, OFF")
endif()
if(teleop_oh_mode STREQUAL "OFF")
  message(STATUS "OpenHaptics backend: disabled (TELEOP_WITH_OPENHAPTICS=OFF)")
  return()
endif()

find_path(OPENHAPTICS_INCLUDE_DIR NAMES HD/hd.h
          HINTS ENV OH_SDK_BASE ENV OPENHAPTICS_ROOT
          PATHS /opt/OpenHaptics/Developer /opt/OpenHaptics /usr/local /usr
          PATH_SUFFIXES include)
find_library(OPENHAPTICS_HD_LIBRARY NAMES HD
             HINTS ENV OH_SDK_BASE ENV OPENHAPTICS_ROOT
             PATHS /opt/OpenHaptics/Developer /opt/OpenHaptics /usr/local /usr
             PATH_SUFFIXES lib lib64 lib/x86_64-linux-gnu)

if(NOT OPENHAPTICS_INCLUDE_DIR OR NOT OPENHAPTICS_HD_LIBRARY)
  if(teleop_oh_mode STREQUAL "ON")
    message(FATAL_ERROR
      "TELEOP_WITH_OPENHAPTICS=ON but the OpenHaptics SDK was not found (HD/hd.h: "
      "${OPENHAPTICS_INCLUDE_DIR}, libHD: ${OPENHAPTICS_HD_LIBRARY}). Install the SDK and set "
      "OH_SDK_BASE, or pass -DOPENHAPTICS_INCLUDE_DIR=... -DOPENHAPTICS_HD_LIBRARY=...")
  endif()
  message(STATUS "OpenHaptics backend: SDK not found, not built (TELEOP_WITH_OPENHAPTICS=AUTO)")
  return()
endif()

message(STATUS "OpenHaptics backend: ${OPENHAPTICS_HD_LIBRARY}")
add_library(teleop_hal_openhaptics STATIC ${TELEOP_OPENHAPTICS_SOURCES})
target_include_directories(teleop_hal_openhaptics PUBLIC $<BUILD_INTERFACE:${hal_include}>)
target_include_directories(teleop_hal_openhaptics SYSTEM PRIVATE ${OPENHAPTICS_INCLUDE_DIR})
target_link_libraries(teleop_hal_openhaptics PUBLIC teleop_control teleop_hal_core
                      ${OPENHAPTICS_HD_LIBRARY} PRIVATE teleop_warnings)
target_link_libraries(teleop_hal_master PUBLIC teleop_hal_openhaptics)
target_compile_definitions(teleop_hal_master PRIVATE TELEOP_HAVE_OPENHAPTICS=1)
