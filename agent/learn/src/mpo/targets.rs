//! Critic targets: n-step bootstrapped returns and Retrace (LEARNING.md section 1). Targets are
//! constants for the critic loss, so Retrace works on plain slices read back from the target
//! networks; its recursion runs backward in time.

use burn::prelude::*;

/// `y = R + discount * bootstrap` for n-step transitions whose reward sum `R` and discount
/// product (`gamma^n`, or 0 past a termination) the replay adder stored.
///
/// # Shapes
/// - `reward_sum`, `discount`, `bootstrap`: `[B]` (bootstrap: `mean_j Q'(s_{t+n}, a_j)` or
///   `E_{a~pi'} Q'(s_{t+n}, a)`); returns `[B]`, detached.
pub fn nstep_target(reward_sum: Tensor<1>, discount: Tensor<1>, bootstrap: Tensor<1>) -> Tensor<1> {
    (reward_sum + discount * bootstrap.detach()).detach()
}

/// Inputs of [`retrace_targets`] for `B` sequences of `T` steps, each slice row-major `[T, B]`
/// except `v` (`[T + 1, B]`).
#[derive(Clone, Copy, Debug)]
pub struct RetraceInputs<'a> {
    /// Rewards `r_t`.
    pub rewards: &'a [f32],
    /// Discounts `gamma_t` (gamma, or 0 where step t terminated the episode).
    pub discounts: &'a [f32],
    /// `Q'(s_t, a_t)` of the actions taken.
    pub q_taken: &'a [f32],
    /// `E_{a~pi} Q'(s_t, a)` for `t = 0..=T` (row 0 is unused).
    pub v: &'a [f32],
    /// `ln pi(a_t|s_t) - ln mu(a_t|s_t)`, the log importance ratio (row 0 is unused).
    pub log_ratio: &'a [f32],
    /// Trace decay lambda (AGENT.md: 0.95).
    pub lambda: f32,
    /// Sequences in the batch.
    pub batch: usize,
}

/// Retrace targets `[T, B]`:
/// `Q^ret_t = r_t + gamma_t (v_{t+1} + c_{t+1} (Q^ret_{t+1} - Q'(s_{t+1}, a_{t+1})))` with
/// `c = lambda * min(1, pi/mu)`, and `Q^ret_{T-1} = r_{T-1} + gamma_{T-1} v_T` at the end.
///
/// # Panics
/// If the slices' lengths disagree with `batch` and one another.
pub fn retrace_targets(x: RetraceInputs) -> Vec<f32> {
    let b = x.batch;
    let t_len = x.rewards.len() / b.max(1);
    assert!(b > 0 && x.rewards.len() == t_len * b, "rewards must be [T, B]");
    assert_eq!(x.discounts.len(), t_len * b, "discounts must be [T, B]");
    assert_eq!(x.q_taken.len(), t_len * b, "q_taken must be [T, B]");
    assert_eq!(x.log_ratio.len(), t_len * b, "log_ratio must be [T, B]");
    assert_eq!(x.v.len(), (t_len + 1) * b, "v must be [T + 1, B]");
    let mut out = vec![0.0; t_len * b];
    for i in 0..b {
        let mut next: Option<f32> = None; // Q^ret_{t+1}
        for t in (0..t_len).rev() {
            let k = t * b + i;
            let tail = match next {
                None => x.v[k + b],
                Some(ret) => {
                    let c = x.lambda * x.log_ratio[k + b].min(0.0).exp();
                    x.v[k + b] + c * (ret - x.q_taken[k + b])
                }
            };
            let ret = x.rewards[k] + x.discounts[k] * tail;
            out[k] = ret;
            next = Some(ret);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// T = 2: Q^ret_1 = 2 + 0.9 * 6 = 7.4; c_1 = 0.95 * min(1, 0.5) = 0.475;
    /// Q^ret_0 = 1 + 0.9 * (4 + 0.475 * (7.4 - 3)) = 6.481.
    #[test]
    fn retrace_by_hand() {
        let inputs = RetraceInputs {
            rewards: &[1.0, 2.0],
            discounts: &[0.9, 0.9],
            q_taken: &[5.0, 3.0],
            v: &[0.0, 4.0, 6.0],
            log_ratio: &[0.0, 0.5f32.ln()],
            lambda: 0.95,
            batch: 1,
        };
        let got = retrace_targets(inputs);
        assert!(
            (got[1] - 7.4).abs() < 1e-5 && (got[0] - 6.481).abs() < 1e-5,
            "{got:?}"
        );
        // A ratio above 1 is truncated to c = lambda.
        let got = retrace_targets(RetraceInputs {
            log_ratio: &[0.0, 3.0],
            ..inputs
        });
        let want = 1.0 + 0.9 * (4.0 + 0.95 * (7.4 - 3.0));
        assert!((got[0] - want).abs() < 1e-5, "{} vs {want}", got[0]);
        // A termination at t = 0 cuts the bootstrap.
        let got = retrace_targets(RetraceInputs {
            discounts: &[0.0, 0.9],
            ..inputs
        });
        assert_eq!(got[0], 1.0);
    }

    /// Two sequences side by side give each one's own targets.
    #[test]
    fn retrace_batches_are_independent() {
        let one = |r: f32| {
            retrace_targets(RetraceInputs {
                rewards: &[r, 2.0],
                discounts: &[0.9, 0.9],
                q_taken: &[5.0, 3.0],
                v: &[0.0, 4.0, 6.0],
                log_ratio: &[0.0, 0.0],
                lambda: 0.95,
                batch: 1,
            })
        };
        let both = retrace_targets(RetraceInputs {
            rewards: &[1.0, -1.0, 2.0, 2.0],
            discounts: &[0.9; 4],
            q_taken: &[5.0, 5.0, 3.0, 3.0],
            v: &[0.0, 0.0, 4.0, 4.0, 6.0, 6.0],
            log_ratio: &[0.0; 4],
            lambda: 0.95,
            batch: 2,
        });
        let (a, b) = (one(1.0), one(-1.0));
        assert_eq!(both, vec![a[0], b[0], a[1], b[1]]);
    }

    #[test]
    fn nstep_target_bootstraps_with_the_stored_discount() {
        let dev = Device::flex();
        let y = nstep_target(
            Tensor::from_floats([1.5, 2.0], &dev),
            Tensor::from_floats([0.81, 0.0], &dev),
            Tensor::from_floats([10.0, 10.0], &dev),
        );
        assert_eq!(y.into_data().try_to_vec::<f32>().unwrap(), vec![1.5 + 8.1, 2.0]);
    }
}
