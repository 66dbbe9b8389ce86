//! Wall-clock pacing and CPU pinning (libc): only the real-time mode and the
//! pinned/unpinned tests use them; nothing here decides a simulated value.

use std::time::Duration;

/// Pins the calling process (all its future threads) to `cpu`.
pub fn pin_to_cpu(cpu: usize) -> Result<(), String> {
    if cpu >= libc::CPU_SETSIZE as usize {
        return Err(format!("CPU index out of range (CPU_SETSIZE {})", libc::CPU_SETSIZE));
    }
    // SAFETY: the cpu_set_t is zeroed then filled by the libc macros; the
    // pointer and size passed to sched_setaffinity describe it exactly.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            return Err(std::io::Error::last_os_error().to_string());
        }
    }
    Ok(())
}

/// A CLOCK_MONOTONIC instant [ns].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct MonoNs(pub u64);

impl MonoNs {
    pub fn now() -> MonoNs {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: ts is a valid timespec to write to.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        MonoNs(ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64)
    }

    pub fn saturating_sub(self, earlier: MonoNs) -> Duration {
        Duration::from_nanos(self.0.saturating_sub(earlier.0))
    }
}

impl std::ops::Add<Duration> for MonoNs {
    type Output = MonoNs;

    fn add(self, d: Duration) -> MonoNs {
        MonoNs(self.0 + d.as_nanos() as u64)
    }
}

/// Sleeps until `t` with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME),
/// resuming after signals until `t` has passed or `interrupted()` says stop.
pub fn sleep_until(t: MonoNs, mut interrupted: impl FnMut() -> bool) {
    let ts = libc::timespec { tv_sec: (t.0 / 1_000_000_000) as libc::time_t, tv_nsec: (t.0 % 1_000_000_000) as libc::c_long };
    loop {
        // SAFETY: ts is a valid timespec; the remaining-time pointer may be null with TIMER_ABSTIME.
        let rc = unsafe { libc::clock_nanosleep(libc::CLOCK_MONOTONIC, libc::TIMER_ABSTIME, &ts, std::ptr::null_mut()) };
        if rc != libc::EINTR || interrupted() {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sleep_until_reaches_the_instant() {
        let t = MonoNs::now() + Duration::from_millis(2);
        sleep_until(t, || false);
        assert!(MonoNs::now() >= t);
    }

    #[test]
    fn bad_cpu_is_an_error() {
        assert!(pin_to_cpu(libc::CPU_SETSIZE as usize + 1).is_err());
    }
}
