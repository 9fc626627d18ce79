#pragma once
// The process's heap kept resident (the real-time Linux recipe, e.g. the Linux Foundation's
// real-time wiki, "Memory for real-time applications"): glibc malloc is told never to serve a
// block by a fresh mmap and never to give the heap's top back to the kernel. Freed memory is
// then reused without page faults. The image path allocates every frame: the renderer's
// canvases (about 1.5 MB at 640x480, supersampled), libapriltag's images and the JPEG
// decoder's buffers; with glibc's defaults each such block came back from the kernel as
// fresh pages, faulted in page by page (docs/timing.md: the page faults and their zeroing
// were most of an image-mode trial's time). The robot's run and the simulator both call it
// once at the start.

namespace canefollow {

/// Sets M_MMAP_MAX to 0 and M_TRIM_THRESHOLD to -1 (mallopt). Returns false when glibc refused
/// either (the process then runs with the defaults).
bool keep_heap_resident();

}  // namespace canefollow
