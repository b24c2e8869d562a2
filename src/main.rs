use std::process::ExitCode;

// Runs allocate and free megabyte-sized map and search arrays many times a second
// on every worker thread; glibc's allocator returns them to the kernel each time,
// and the resulting unmaps stall the other threads (measured: 2 threads ran the
// 180-run experiment 1.5x faster than 1, against 2.0x for two separate processes).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    pathlab::cli::main()
}
