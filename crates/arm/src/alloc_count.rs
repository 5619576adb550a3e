//! A counting global allocator for the tests that prove the real-time paths (the
//! kinematics, dynamics, contact, plant and controller calls) allocate nothing.
//!
//! Install it in a test binary and read the count of the thread under test around
//! the calls:
//!
//! ```text
//! #[global_allocator]
//! static GLOBAL: arm::alloc_count::CountingAllocator = arm::alloc_count::CountingAllocator;
//! let before = arm::alloc_count::allocations_on_this_thread();
//! // … the calls …
//! assert_eq!(arm::alloc_count::allocations_on_this_thread() - before, 0);
//! ```
//!
//! The count is per thread, so the test harness's own threads never add to it;
//! `alloc` and `realloc` count, `dealloc` does not.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the allocator may run while the thread's locals are torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

/// The system allocator, counting every allocation and reallocation per thread.
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (and reallocations) this thread has made through
/// [`CountingAllocator`] since it started.
pub fn allocations_on_this_thread() -> usize {
    ALLOCATIONS.try_with(|c| c.get()).unwrap_or(0)
}
