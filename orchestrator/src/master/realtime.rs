//! `orchestrator run --realtime`: what a 1 kHz loop next to a real arm does to keep its worst
//! case short — memory locked (no page faults in the loop), the loop thread under SCHED_FIFO
//! (no preemption by ordinary threads, the results writer included) and pinned to one CPU
//! (no migration). Each step is tried on its own; what the system refuses (no privilege, one
//! CPU) is reported as a warning and the run goes on without it.

/// SCHED_FIFO priority of the loop thread: above every ordinary thread, below the kernel's own
/// real-time threads (which use 99 and 50 on PREEMPT_RT kernels).
const LOOP_PRIORITY: i32 = 40;

/// What `enter` achieved, for the run's messages.
#[derive(Debug, Clone, Default)]
pub struct RealtimeReport {
    /// The CPUs the thread could run on before (restored by [`leave`]).
    allowed_cpus: Vec<usize>,
    pub memory_locked: bool,
    pub fifo_priority: Option<i32>,
    pub cpu: Option<usize>,
    /// Why a step was not taken, one line each.
    pub warnings: Vec<String>,
}

impl RealtimeReport {
    /// One line for the log: what is in effect.
    pub fn summary(&self) -> String {
        format!(
            "realtime: memory {}, scheduling {}, {}",
            if self.memory_locked {
                "locked"
            } else {
                "not locked"
            },
            self.fifo_priority
                .map_or("ordinary".to_owned(), |p| format!("SCHED_FIFO {p}")),
            self.cpu
                .map_or("not pinned".to_owned(), |c| format!("pinned to CPU {c}"))
        )
    }
}

/// Locks memory, raises the calling thread to SCHED_FIFO and pins it to the last CPU it may
/// run on (the others stay free for the results writer and the system). Call it on the loop's
/// thread after the threads it should not share a CPU with were started.
pub fn enter() -> RealtimeReport {
    let mut report = RealtimeReport::default();
    // SAFETY: plain system calls on the calling process/thread with valid arguments.
    unsafe {
        if libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) == 0 {
            report.memory_locked = true;
        } else {
            report.warnings.push(format!(
                "mlockall failed ({}): page faults may lengthen steps",
                std::io::Error::last_os_error()
            ));
        }
        let mut allowed: libc::cpu_set_t = std::mem::zeroed();
        let size = std::mem::size_of::<libc::cpu_set_t>();
        if libc::sched_getaffinity(0, size, &mut allowed) == 0 {
            let cpus: Vec<usize> = (0..libc::CPU_SETSIZE as usize)
                .filter(|&c| libc::CPU_ISSET(c, &allowed))
                .collect();
            report.allowed_cpus = cpus.clone();
            match cpus.last() {
                Some(&last) if cpus.len() > 1 => {
                    let mut one: libc::cpu_set_t = std::mem::zeroed();
                    libc::CPU_SET(last, &mut one);
                    if libc::sched_setaffinity(0, size, &one) == 0 {
                        report.cpu = Some(last);
                    } else {
                        report.warnings.push(format!(
                            "cannot pin the loop to CPU {last} ({})",
                            std::io::Error::last_os_error()
                        ));
                    }
                }
                _ => report
                    .warnings
                    .push("one CPU only: the loop is not pinned".to_owned()),
            }
        }
        let param = libc::sched_param {
            sched_priority: LOOP_PRIORITY,
        };
        if libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 {
            report.fifo_priority = Some(LOOP_PRIORITY);
        } else {
            report.warnings.push(format!(
                "SCHED_FIFO refused ({}): the loop runs with ordinary priority (needs root or \
                 CAP_SYS_NICE)",
                std::io::Error::last_os_error()
            ));
        }
    }
    report
}

/// Undoes [`enter`] on the same thread once the loop is over: ordinary scheduling, every CPU it
/// had, memory unlocked (the plots after the loop run in parallel threads, which would inherit
/// both the priority and the single CPU).
pub fn leave(report: &RealtimeReport) {
    // SAFETY: as in `enter`.
    unsafe {
        if report.fifo_priority.is_some() {
            let param = libc::sched_param { sched_priority: 0 };
            libc::sched_setscheduler(0, libc::SCHED_OTHER, &param);
        }
        if report.cpu.is_some() {
            let mut all: libc::cpu_set_t = std::mem::zeroed();
            for &c in &report.allowed_cpus {
                libc::CPU_SET(c, &mut all);
            }
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &all);
        }
        if report.memory_locked {
            libc::munlockall();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CPUs the calling thread may run on.
    fn affinity() -> Vec<usize> {
        // SAFETY: a zeroed cpu_set_t is valid; the call fills it for the calling thread.
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            assert_eq!(
                libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set),
                0
            );
            (0..libc::CPU_SETSIZE as usize)
                .filter(|&c| libc::CPU_ISSET(c, &set))
                .collect()
        }
    }

    #[test]
    fn entering_and_leaving_restores_the_thread() {
        // On a thread of its own, so the test runner's threads keep their settings.
        std::thread::spawn(|| {
            let (policy_before, cpus_before) = (unsafe { libc::sched_getscheduler(0) }, affinity());
            let report = enter();
            // Whatever the machine allows, the report says what is in effect.
            let policy = unsafe { libc::sched_getscheduler(0) };
            assert_eq!(policy == libc::SCHED_FIFO, report.fifo_priority.is_some());
            match report.cpu {
                Some(cpu) => assert_eq!(affinity(), vec![cpu]),
                None => assert_eq!(affinity(), cpus_before),
            }
            assert!(report.summary().starts_with("realtime: memory "));
            leave(&report);
            assert_eq!(unsafe { libc::sched_getscheduler(0) }, policy_before);
            assert_eq!(affinity(), cpus_before);
        })
        .join()
        .unwrap();
    }
}
