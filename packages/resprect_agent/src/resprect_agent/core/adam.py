"""torch's fused Adam with its per-step bookkeeping done once: the same state, the same numbers.

``torch.optim.Adam.step`` regathers and regroups its tensors on every call, which costs more than
the fused kernel itself for networks of SAC's size (~0.3 ms a step on CPU, three optimisers per
update). After the first step this class keeps the tensor lists and calls the kernel directly;
state dicts are torch's own, so checkpoints and warm starts see a plain Adam. ``step_unhooked``
also skips the wrapper torch puts around every optimiser's ``step`` (a profiler range and the
step-hook loops, ~0.1 ms a call on CPU).
"""

from __future__ import annotations

import torch


class FusedAdam(torch.optim.Adam):
    """Adam(fused=True) whose step after the first one is one step-count add and one kernel."""

    def __init__(self, params, lr: float) -> None:
        super().__init__(params, lr=lr, fused=True)
        self._lists: tuple[list[torch.Tensor], ...] | None = None

    def __setstate__(self, state: dict) -> None:
        """Unpickled or deep-copied: torch keeps only its own fields, so gather anew."""
        super().__setstate__(state)
        self._lists = None

    def load_state_dict(self, state_dict: dict) -> None:
        """torch's loader; the cached tensor lists point at the replaced state, so drop them."""
        super().load_state_dict(state_dict)
        self._lists = None

    @torch.no_grad()
    def step(self, closure=None) -> None:
        """One Adam step of every parameter (each must have a gradient)."""
        if closure is not None:
            super().step(closure)
            self._lists = self._gather()
            return
        self.step_unhooked()

    @torch.no_grad()
    def step_unhooked(self) -> None:
        """``step()`` outside torch's wrapper: after the first step (torch's own), hooks
        registered with ``register_step_pre_hook`` / ``_post_hook`` are not called (the SAC
        update registers none)."""
        if self._lists is None:
            super().step()
            self._lists = self._gather()
            return
        params, exp_avgs, exp_avg_sqs, steps = self._lists
        group = self.param_groups[0]
        beta1, beta2 = group["betas"]
        torch._foreach_add_(steps, 1)
        torch._fused_adam_(
            params,
            [p.grad for p in params],
            exp_avgs,
            exp_avg_sqs,
            [],
            steps,
            lr=group["lr"],
            beta1=beta1,
            beta2=beta2,
            weight_decay=group["weight_decay"],
            eps=group["eps"],
            amsgrad=False,
            maximize=False,
        )

    def _gather(self) -> tuple[list[torch.Tensor], ...] | None:
        """The parameters and their state tensors, when the fast path applies to all of them."""
        if len(self.param_groups) != 1:
            return None
        group = self.param_groups[0]
        params = group["params"]
        options = ("amsgrad", "maximize", "differentiable", "decoupled_weight_decay")
        if any(group.get(k) for k in options) or any(p not in self.state for p in params):
            return None
        states = [self.state[p] for p in params]
        return (
            list(params),
            [s["exp_avg"] for s in states],
            [s["exp_avg_sq"] for s in states],
            [s["step"] for s in states],
        )
