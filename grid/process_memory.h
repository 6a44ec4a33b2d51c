#pragma once
// One process-wide allocator setting for every module that needs it.

namespace hcpp::grid {

// glibc hands every block over 128 KiB back to the kernel on free and maps fresh zero pages on
// the next allocation. torch's CPU allocator and oneDNN (planner/rl) allocate and free
// multi-megabyte activations on every layer, and GDAL's warper and block cache (the task-map
// stage) buffers of a few MB again and again; kept in the heap (below 1 GiB) they are reused
// instead of being faulted in afresh. Measured on the 2-core machine: a 3x3 depthwise
// convolution over [256, 32, 12, 12] forward + backward took 15.8 ms, 3.7 ms with freed memory
// kept. Idempotent; the first call sets it.
void keepFreedMemoryInHeap();

}  // namespace hcpp::grid
