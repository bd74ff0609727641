# renderer/capture/ — PNG, JPEG and OpenEXR encoders writing into memory, plus the decoders tests
# use. CPU only, so it builds and is tested on machines without Vulkan.
add_library(rn_capture STATIC rn_membuf.c rn_png.c rn_jpeg.c rn_exr.c)
target_include_directories(rn_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)

# OpenEXR's pkg-config module names the C++ libraries too (OpenEXR, Iex, IlmThread, Imath);
# the encoder only uses the C core, so link that alone when it can be found next to them.
find_library(RN_OPENEXRCORE_LIB NAMES OpenEXRCore-3_1 OpenEXRCore-3_2 OpenEXRCore-3_3 OpenEXRCore
             HINTS ${OPENEXR_LIBRARY_DIRS})
if(RN_OPENEXRCORE_LIB)
  target_include_directories(rn_capture SYSTEM PUBLIC ${OPENEXR_INCLUDE_DIRS})
  target_link_libraries(rn_capture PUBLIC ${RN_OPENEXRCORE_LIB})
else()
  target_link_libraries(rn_capture PUBLIC PkgConfig::OPENEXR)
endif()
target_link_libraries(rn_capture PUBLIC PkgConfig::PNG PkgConfig::TURBOJPEG rn_status Threads::Threads)
