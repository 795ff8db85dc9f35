//! Runs the azbias core on an emulated Cortex-M4F (QEMU mps2-an386): simulates the paper-size problem, solves it
//! with Levenberg–Marquardt and Hooke–Jeeves, and prints the biases over semihosting. No allocator is linked.
#![no_std]
#![no_main]

use core::fmt::Write;

use azbias_core::paper::{write_paper_results, PaperHookeJeeves, PaperLm, PaperProblem, PaperStorage};
use azbias_core::solve::Estimate;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};

/// Same seed as `tests/cortex-m/run.sh` gives the host's side (`tests/cortex-m-host`).
const SEED: u64 = 1;

#[entry]
fn main() -> ! {
    let mut out = match hio::hstdout() {
        Ok(out) => out,
        Err(()) => exit(false),
    };
    let _ = writeln!(
        out,
        "memory problem {} lm {} hj {} estimate {} bytes",
        core::mem::size_of::<PaperProblem>(),
        core::mem::size_of::<PaperLm>(),
        core::mem::size_of::<PaperHookeJeeves>(),
        core::mem::size_of::<Estimate<4, PaperStorage>>(),
    );
    let ok = write_paper_results(&mut out, SEED).is_ok();
    exit(ok)
}

fn exit(success: bool) -> ! {
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut out) = hio::hstderr() {
        let _ = writeln!(out, "panic: {info}");
    }
    exit(false)
}
