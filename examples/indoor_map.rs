//! Prints the synthetic indoor map of the path benchmarks as pathlab's map JSON,
//! for load runs against a server: `cargo run --release --example indoor_map 400`.

fn main() {
    let cells: usize = match std::env::args().nth(1).map(|a| a.parse::<usize>()) {
        None => 400,
        Some(Ok(n)) if (100..=4000).contains(&n) && n.is_multiple_of(100) => n,
        Some(_) => {
            eprintln!("usage: indoor_map [CELLS]  (a multiple of 100 up to 4000, default 400)");
            std::process::exit(2);
        }
    };
    println!("{}", pathlab_core::occupancy::indoor(cells).to_json());
}
