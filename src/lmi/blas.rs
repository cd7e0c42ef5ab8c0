//! The BLAS thread count of the whole process.
//!
//! Call [`single_threaded_blas`] once, before the first solve, for reproducible results (the
//! `lmisyn` binary does).
//!
//! Clarabel's PSD cones call the system OpenBLAS on small dense blocks, and lmisyn parallelises
//! over vertices, problems and models itself (rayon): OpenBLAS's own threads only oversubscribe
//! the cores, and their reduction order makes results differ from run to run (measured: two
//! robust H∞ TWIP runs gave γ = 11.138 and 11.157 with OpenBLAS threads, identical results with
//! one; one robust H2 TWIP design took 5.0 s of CPU with them, 2.5 s without).

extern "C" {
    /// OpenBLAS's run-time thread count (the system OpenBLAS that Clarabel's PSD cones link).
    fn openblas_set_num_threads(num_threads: std::os::raw::c_int);
}

/// Makes OpenBLAS single-threaded; call before any BLAS work.
pub fn single_threaded_blas() {
    // SAFETY: a plain setter of OpenBLAS's global thread count, called before any BLAS work.
    unsafe { openblas_set_num_threads(1) };
}
