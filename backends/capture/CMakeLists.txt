# The cameras behind the seam (docs/capture.md): capture threads, MJPEG to grey, the newest
# frame per camera for the loop, frame accounting, recordings and their player; the thin V4L2
# layer (src/v4l2_device.cpp) is the only part that touches a device.
cf_library(capture
  SOURCES src/frame_mailbox.cpp src/frame_accounting.cpp src/mjpeg.cpp src/frame_recording.cpp
          src/frame_recorder.cpp src/recording_player.cpp src/recording_cameras.cpp
          src/capture_source.cpp src/v4l2_device.cpp src/v4l2_capture.cpp
  DEPS canefollow::seam opencv_core Threads::Threads
  PRIVATE_DEPS opencv_imgcodecs)
cf_test(capture_test SOURCES test/capture_test.cpp test/recording_test.cpp
        DEPS canefollow::capture opencv_imgcodecs opencv_imgproc)
# Copies a recording with dropped frames, frozen and unplugged cameras put in, for the
# end-to-end tests of `canefollow run --frames` (apps/canefollow/test/run_faults_test.sh).
add_executable(cf_fault_recording test/fault_recording.cpp)
target_compile_options(cf_fault_recording PRIVATE ${CANEFOLLOW_WARNINGS})
target_link_libraries(cf_fault_recording PRIVATE canefollow::capture)
