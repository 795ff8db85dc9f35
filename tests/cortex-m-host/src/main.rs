//! Solves the paper-size problem on the host and prints what `tests/cortex-m` prints on the emulated Cortex-M4,
//! so the two can be compared line by line. Usage: `cargo run --release -p azbias-cortex-m-host [SEED]`.

fn main() {
    let seed = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut text = String::new();
    azbias_core::paper::write_paper_results(&mut text, seed).expect("formatting into a String cannot fail");
    print!("{text}");
}
