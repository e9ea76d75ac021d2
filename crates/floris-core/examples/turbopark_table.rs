//! Writes floris-core's TurbOPark overlap table (every node of FLORIS's 0.01 grid, computed by
//! `wake::velocity::turbopark::overlap`) as raw little-endian f64, d major (1001 × 2001), for
//! `scripts/compare_turbopark_table.py`, which compares it with FLORIS's own table.
//!
//! `cargo run -p floris-core --release --example turbopark_table -- target/turbopark_table.f64`

use floris_core::wake::velocity::turbopark::{OverlapTable, TABLE_D_MAX, TABLE_RHO_MAX};
use std::io::Write;

fn main() -> std::io::Result<()> {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "turbopark_table.f64".into());
    let (n_d, n_rho) = (
        (TABLE_D_MAX * 100.0) as usize + 1,
        (TABLE_RHO_MAX * 100.0) as usize + 1,
    );
    let table = OverlapTable::get();
    let start = std::time::Instant::now();
    let mut bytes = Vec::with_capacity(n_d * n_rho * 8);
    for i in 0..n_d {
        for j in 0..n_rho {
            bytes.extend_from_slice(&table.node(i, j).to_le_bytes());
        }
    }
    let secs = start.elapsed().as_secs_f64();
    std::fs::File::create(&path)?.write_all(&bytes)?;
    println!("{n_d} x {n_rho} nodes in {secs:.2} s (one thread) -> {path}");
    Ok(())
}
