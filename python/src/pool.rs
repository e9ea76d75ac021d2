//! The Rust thread pool the package's work runs on.
//!
//! By default rayon's global pool (`RAYON_NUM_THREADS` or one thread per core). A Dask worker
//! process sets a smaller pool with `set_num_threads` so that workers × threads does not
//! oversubscribe the machine's cores; the work of floris-core (its own `par_iter`s included)
//! then runs inside that pool.
//!
//! A `fork()`ed child (a `multiprocessing` worker, as FLORIS's layout optimiser starts) does
//! not get the parent's pool threads: waiting on them would hang. The package calls
//! [`_after_fork_in_child`] from `os.register_at_fork`, which gives the child a pool of its own.

use std::sync::{Arc, RwLock};

use pyo3::prelude::*;

use crate::errors::{Kind, py_error};

static POOL: RwLock<Option<Arc<rayon::ThreadPool>>> = RwLock::new(None);

/// Runs `work` on the configured pool (rayon's global pool when none is set).
pub fn install<T: Send>(work: impl FnOnce() -> T + Send) -> T {
    let pool = POOL.read().map(|p| p.clone()).unwrap_or(None);
    match pool {
        Some(pool) => pool.install(work),
        None => work(),
    }
}

/// Sets the number of Rust threads for the work of this process (0 = one per core).
#[pyfunction]
pub fn set_num_threads(py: Python<'_>, n: usize) -> PyResult<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| {
            py_error(
                py,
                Kind::Internal,
                format!("cannot build the thread pool: {e}"),
            )
        })?;
    match POOL.write() {
        Ok(mut slot) => {
            *slot = Some(Arc::new(pool));
            Ok(())
        }
        Err(_) => Err(py_error(
            py,
            Kind::Internal,
            "the thread-pool lock is poisoned".into(),
        )),
    }
}

/// In a `fork()`ed child: a new pool of the parent's size in place of the one whose threads
/// stayed in the parent. The old pool is leaked, not dropped: its locks may be held by
/// threads that do not exist in the child.
#[pyfunction]
pub fn _after_fork_in_child() {
    let Ok(mut slot) = POOL.try_write() else {
        return; // held while the parent forked: nothing safe to do
    };
    let n = slot
        .as_ref()
        .map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    if let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(n).build()
        && let Some(old) = slot.replace(Arc::new(pool))
    {
        std::mem::forget(old);
    }
}

/// The number of Rust threads the work of this process runs on.
#[pyfunction]
pub fn get_num_threads() -> usize {
    install(rayon::current_num_threads)
}
