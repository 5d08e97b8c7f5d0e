//! The collective operations data-parallel training needs (docs/cluster.md): element-wise sums and
//! gathers over the processes of one run. A single process is the identity ([`Single`]); several
//! processes started by `mpirun` talk over MPI ([`Mpi`], the `mpi` cargo feature). Every rank calls
//! every operation in the same order with buffers of the same length, as MPI requires.

use std::sync::Arc;

/// What this rank has sent through the collective so far (for the throughput figures of
/// docs/cluster.md): calls, bytes of its own buffers, and wall time inside the calls (waiting for the
/// slowest rank included).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Traffic {
    pub calls: u64,
    pub bytes: u64,
    pub seconds: f64,
}

/// The ranks of one training run.
pub trait Collective: Send + Sync {
    /// This process's index, 0 .. size.
    fn rank(&self) -> usize;
    /// How many processes train together.
    fn size(&self) -> usize;
    /// Element-wise sum over all ranks, in place on every rank.
    fn sum_f64(&self, buf: &mut [f64]);
    fn sum_f32(&self, buf: &mut [f32]);
    /// Every rank's `local` (the same length on each) concatenated in rank order, on every rank.
    fn gather_f64(&self, local: &[f64]) -> Vec<f64>;
    fn gather_f32(&self, local: &[f32]) -> Vec<f32>;
    fn gather_u64(&self, local: &[u64]) -> Vec<u64>;
    /// Totals since the start ([`Traffic`]); nothing for one process.
    fn traffic(&self) -> Traffic {
        Traffic::default()
    }

    /// True on every rank when it is true on any (a Ctrl-C seen by one rank stops all at one update).
    fn any(&self, flag: bool) -> bool {
        let mut v = [flag as u8 as f64];
        self.sum_f64(&mut v);
        v[0] > 0.0
    }
}

/// One process: every operation is the identity.
pub struct Single;

impl Collective for Single {
    fn rank(&self) -> usize {
        0
    }
    fn size(&self) -> usize {
        1
    }
    fn sum_f64(&self, _buf: &mut [f64]) {}
    fn sum_f32(&self, _buf: &mut [f32]) {}
    fn gather_f64(&self, local: &[f64]) -> Vec<f64> {
        local.to_vec()
    }
    fn gather_f32(&self, local: &[f32]) -> Vec<f32> {
        local.to_vec()
    }
    fn gather_u64(&self, local: &[u64]) -> Vec<u64> {
        local.to_vec()
    }
}

/// The collective of this process: MPI's world when the `mpi` feature is built and the process was
/// started by an MPI launcher (`mpirun`, `srun`), else [`Single`].
pub fn from_environment() -> crate::Result<Arc<dyn Collective>> {
    #[cfg(feature = "mpi")]
    if mpi_impl::launched_by_mpi() {
        return Ok(Arc::new(mpi_impl::Mpi::init()?));
    }
    Ok(Arc::new(Single))
}

#[cfg(feature = "mpi")]
pub use mpi_impl::Mpi;

#[cfg(feature = "mpi")]
mod mpi_impl {
    use std::sync::Mutex;
    use std::time::Instant;

    use mpi::collective::SystemOperation;
    use mpi::environment::Universe;
    use mpi::topology::SimpleCommunicator;
    use mpi::traits::*;
    use mpi::Threading;

    use super::{Collective, Traffic};

    /// Variables MPI launchers set (Open MPI, MPICH/Hydra, PMIx, Slurm with PMI).
    const LAUNCHER_VARS: [&str; 4] = ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"];

    pub(super) fn launched_by_mpi() -> bool {
        LAUNCHER_VARS.iter().any(|v| std::env::var_os(v).is_some())
    }

    /// MPI's world communicator. MPI is initialised at the `Serialized` threading level and every call
    /// goes through `lock`, so the handle may be shared between threads (rayon's workers never call it).
    pub struct Mpi {
        world: SimpleCommunicator,
        /// Serialises the calls and counts them.
        lock: Mutex<Traffic>,
        _universe: Universe,
    }

    // SAFETY: the communicator is a handle MPI allows any thread to use under `Threading::Serialized`,
    // provided no two calls overlap; `lock` serialises every call made through this type.
    unsafe impl Send for Mpi {}
    unsafe impl Sync for Mpi {}

    impl Mpi {
        pub fn init() -> crate::Result<Mpi> {
            let (universe, level) = mpi::initialize_with_threading(Threading::Serialized)
                .ok_or_else(|| {
                    crate::Error::Mpi("MPI was already initialised in this process".into())
                })?;
            if !matches!(level, Threading::Serialized | Threading::Multiple) {
                return Err(crate::Error::Mpi(format!(
                    "this MPI library offers threading level {level:?}, training needs Serialized"
                )));
            }
            Ok(Mpi {
                world: universe.world(),
                lock: Mutex::new(Traffic::default()),
                _universe: universe,
            })
        }

        /// Runs one call under the lock, counting it.
        fn counted<R>(&self, bytes: usize, call: impl FnOnce() -> R) -> R {
            let mut traffic = self.lock.lock().expect("mpi lock");
            let t0 = Instant::now();
            let r = call();
            traffic.calls += 1;
            traffic.bytes += bytes as u64;
            traffic.seconds += t0.elapsed().as_secs_f64();
            r
        }

        fn gather<T: Clone + Default + mpi::datatype::Equivalence>(&self, local: &[T]) -> Vec<T> {
            let mut out = vec![T::default(); local.len() * self.world.size() as usize];
            self.counted(std::mem::size_of_val(local), || {
                self.world.all_gather_into(local, &mut out[..])
            });
            out
        }

        fn sum<T: Clone + mpi::datatype::Equivalence>(&self, buf: &mut [T]) {
            let send = buf.to_vec();
            self.counted(std::mem::size_of_val(buf), || {
                self.world
                    .all_reduce_into(&send[..], buf, SystemOperation::sum())
            });
        }
    }

    impl Collective for Mpi {
        fn rank(&self) -> usize {
            self.world.rank() as usize
        }
        fn size(&self) -> usize {
            self.world.size() as usize
        }
        fn sum_f64(&self, buf: &mut [f64]) {
            self.sum(buf)
        }
        fn sum_f32(&self, buf: &mut [f32]) {
            self.sum(buf)
        }
        fn gather_f64(&self, local: &[f64]) -> Vec<f64> {
            self.gather(local)
        }
        fn gather_f32(&self, local: &[f32]) -> Vec<f32> {
            self.gather(local)
        }
        fn gather_u64(&self, local: &[u64]) -> Vec<u64> {
            self.gather(local)
        }
        fn traffic(&self) -> Traffic {
            *self.lock.lock().expect("mpi lock")
        }
    }
}
