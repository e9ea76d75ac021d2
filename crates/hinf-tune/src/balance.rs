//! Matrix balancing before an eigenvalue solve (the companion matrices of `poly`, the
//! state matrices of `ss`, the Hamiltonians of `norm`).

use faer::Mat;

/// Balances a square matrix in place by a diagonal similarity D⁻¹MD with power-of-two entries
/// (Parlett–Reinsch, as LAPACK's gebal). faer's eigenvalue routines do not balance, and badly
/// scaled matrices (companion forms, Hamiltonians) then lose digits. Returns D's diagonal.
pub fn balance_in_place(m: &mut Mat<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut d = vec![1.0; n];
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += m[(j, i)].abs();
                    r += m[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let (mut f, mut cc, mut rr) = (1.0, c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if cc + rr < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    m[(j, i)] *= f;
                    m[(i, j)] /= f;
                }
            }
        }
        if done {
            break;
        }
    }
    d
}
