#pragma once

namespace ulysse {

// Makes glibc keep image-sized blocks (a 640x480 frame, its gradients, a
// frame message) in the heap instead of mapping them for each allocation and
// unmapping them at free. A process that allocates such blocks per frame
// otherwise pays their page faults again on every frame: measured with
// bench/replay at 32 robots, 1.1 ms of kernel time per frame on the server's
// workers, and a sixth of the replay client's CPU. Freed memory is reused and
// returned to the kernel only past 512 MiB. Call once, early in main.
void KeepLargeBuffersInHeap();

}  // namespace ulysse
