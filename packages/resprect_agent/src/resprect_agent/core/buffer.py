"""Replay buffer storing each observation once, on preallocated torch tensors."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

from resprect_agent.errors import CheckpointError, ConfigError


class Batch(NamedTuple):
    """A sampled minibatch; ``terminated`` excludes truncation so truncated steps bootstrap.

    With n-step returns, ``rewards`` are the discounted sums of up to n rewards, ``next_obs``
    the observation after the last of them and ``horizon`` how many there are (the bootstrap's
    discount is gamma ** horizon); ``horizon`` None: one step each.
    """

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    terminated: torch.Tensor
    demos: int = 0  # the first ``demos`` rows are demonstration transitions
    horizon: torch.Tensor | None = None

    def discount(self, gamma: float) -> torch.Tensor | float:
        """The bootstrap's discount of each row: gamma, or gamma ** horizon with n-step rows."""
        return gamma if self.horizon is None else gamma**self.horizon


class ReplayBuffer:
    """FIFO of up to ``capacity`` (obs, action, reward, next_obs, terminated), sampled uniformly.

    Observations live in a ring of ``capacity + 1`` slots; a transition whose obs is in slot p has
    its next_obs in slot p + 1, so the steps of an episode share slots and each observation is
    stored once. An episode's last next_obs keeps its slot: ``capacity`` transitions fit when the
    episode never ends, one fewer per episode end among them (about ``capacity * L / (L + 1)``
    with L-step episodes). A new episode is recognised by an obs that differs from the previous
    next_obs, so callers need not say how an episode ended. Row p holds slot p's obs and the
    action, reward and terminated of the transition starting there, so a minibatch is one gather.
    Transitions are numbered in the order added; each records the position (slot count from the
    start, never wrapped) of its obs, and an add drops the oldest whose slots it would overwrite.
    """

    def __init__(self, capacity: int, obs_dim: int, act_dim: int, device: torch.device) -> None:
        if capacity < 1:
            raise ConfigError(f"replay buffer capacity is {capacity}; set buffer_size >= 1")
        self.capacity, self.obs_dim, self.act_dim, self.device = capacity, obs_dim, act_dim, device
        self.slots = capacity + 1
        _check_fits(capacity, obs_dim + act_dim + 2, device)
        self._rows = torch.zeros(self.slots, obs_dim + act_dim + 2, device=device)
        # obs position of each transition, at its number % capacity
        self._positions = torch.zeros(capacity, dtype=torch.int64)
        self._device_positions = self._positions.to(device)  # the same tensor on the CPU
        self._added = 0  # transitions ever added; the live ones are numbered added-size..added-1
        self._size = 0
        self._end = -1  # position of the newest next_obs
        self._last_next = torch.empty(0)

    def __len__(self) -> int:
        return self._size

    def add(
        self,
        obs: np.ndarray,
        action: np.ndarray,
        reward: float,
        next_obs: np.ndarray,
        terminated: bool,
    ) -> None:
        """Store one transition, dropping the oldest ones whose slots it needs."""
        obs_t = torch.as_tensor(obs, dtype=torch.float32)
        next_t = torch.as_tensor(next_obs, dtype=torch.float32)
        same = self._size > 0 and torch.equal(obs_t, self._last_next)
        start = self._end if same else self._end + 1
        while self._size and self._oldest_position() < start + 2 - self.slots:
            self._size -= 1
        action_t = torch.as_tensor(action, dtype=torch.float32)
        row = torch.cat([obs_t, action_t, torch.tensor([float(reward), float(terminated)])])
        self._rows[start % self.slots] = row
        self._rows[(start + 1) % self.slots, : self.obs_dim] = next_t
        number = self._added % self.capacity
        self._positions[number] = start
        self._device_positions[number] = start
        self._added, self._size, self._end = self._added + 1, self._size + 1, start + 1
        self._last_next = next_t.clone()

    def _oldest_position(self) -> int:
        """Position of the obs of the oldest live transition."""
        return int(self._positions[(self._added - self._size) % self.capacity])

    def sample(self, batch_size: int, n_step: int = 1, gamma: float = 1.0) -> Batch:
        """A uniform minibatch (with replacement) drawn with torch's global RNG; with
        ``n_step`` > 1 each row's return runs up to n steps on in its episode (``n_step_rows``)."""
        if not self._size:
            raise ValueError("cannot sample an empty replay buffer; add transitions first")
        ages = torch.randint(0, self._size, (batch_size,), device=self.device)
        return self._gather(ages) if n_step == 1 else self.n_step_rows(ages, n_step, gamma)

    def n_step_rows(self, ages: torch.Tensor, n_step: int, gamma: float) -> Batch:
        """The transitions of these ages with their n-step returns: the rewards of the next
        transitions of the same episode, discounted, up to ``n_step`` of them, to its end or to
        the newest transition; a transition continues another when its obs slot follows it."""
        j = torch.arange(n_step, device=self.device)
        later = ages[:, None] + j  # (B, n): ages of the transitions that could follow
        numbers = (later.clamp(max=self._size - 1) + (self._added - self._size)) % self.capacity
        positions = self._device_positions[numbers]
        start = positions[:, 0]
        columns = self._rows[positions % self.slots, self.obs_dim + self.act_dim :]
        rewards, terminated = columns[..., 0], columns[..., 1]
        follows = (later < self._size) & (positions == start[:, None] + j)
        follows[:, 1:] &= terminated[:, :-1] == 0
        included = follows.cummin(1).values  # a step counts when every one before it does
        steps = included.sum(1)
        last = (steps - 1)[:, None]
        here, there = self._slot_rows(start, steps)
        return Batch(
            here[:, : self.obs_dim],
            here[:, self.obs_dim : self.obs_dim + self.act_dim],
            (rewards * gamma**j * included).sum(1),
            there[:, : self.obs_dim],
            terminated.gather(1, last).squeeze(1),
            horizon=steps.float(),
        )

    def transitions(self) -> Batch:
        """Every live transition, oldest first."""
        return self._gather(torch.arange(self._size, device=self.device))

    def _gather(self, ages: torch.Tensor) -> Batch:
        """The transitions of these ages (0: the oldest), obs and next_obs rows in one gather."""
        numbers = (ages + (self._added - self._size)) % self.capacity
        start = self._device_positions.index_select(0, numbers)
        here, there = self._slot_rows(start, 1)
        obs, actions, rewards, terminated = here.split((self.obs_dim, self.act_dim, 1, 1), dim=1)
        return Batch(
            obs, actions, rewards.squeeze(1), there[:, : self.obs_dim], terminated.squeeze(1)
        )

    def _slot_rows(
        self, start: torch.Tensor, ahead: torch.Tensor | int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The rows of slots ``start`` (a transition's obs) and ``start + ahead`` (the next obs
        it bootstraps from), in one gather."""
        rows = self._rows.index_select(0, torch.cat([start, start + ahead]) % self.slots)
        return rows[: len(start)], rows[len(start) :]

    def state_dict(self) -> dict:
        """The live transitions' positions and the rows of the slots they span, oldest first."""
        numbers = (torch.arange(self._size) + (self._added - self._size)) % self.capacity
        positions = self._positions[numbers]
        first = int(positions[0]) if self._size else self._end + 1
        span = torch.arange(first, self._end + 1) % self.slots
        return {
            "added": self._added,
            "end": self._end,
            "positions": positions,
            "rows": self._rows.index_select(0, span.to(self.device)).cpu(),
        }

    def load_state_dict(self, state: dict) -> None:
        """Restore what ``state_dict`` returned: the same transitions, sampled alike."""
        if "positions" not in state:
            raise CheckpointError(
                "the checkpoint's replay buffer has an older layout (obs and next_obs per "
                "transition); resume from a checkpoint of this version or start a new run"
            )
        positions, rows = state["positions"], state["rows"]
        if len(rows) > self.slots:
            raise CheckpointError(
                f"the checkpoint's replay buffer spans {len(rows)} slots, this one has "
                f"{self.slots}; resume with a buffer_size of at least {len(rows) - 1}"
            )
        self._added, self._end, self._size = state["added"], state["end"], len(positions)
        numbers = (torch.arange(self._size) + (self._added - self._size)) % self.capacity
        self._positions[numbers] = positions
        self._device_positions[numbers.to(self.device)] = positions.to(self.device)
        if self._size:
            span = torch.arange(int(positions[0]), self._end + 1) % self.slots
            self._rows.index_copy_(0, span.to(self.device), rows.to(self.device))
            self._last_next = rows[-1, : self.obs_dim].clone()


def _check_fits(capacity: int, width: int, device: torch.device) -> None:
    """Raise before allocating a buffer the device cannot hold (it would fail hours later)."""
    free = available_bytes(device)
    row = 4 * width + 8  # float32 row, int64 position
    need = (capacity + 1) * row
    if free is not None and need > free:
        raise ConfigError(
            f"a replay buffer of {capacity:,} transitions of {width - 2} floats needs "
            f"{_size(need)}, {device} has {_size(free)} available; "
            f"set buffer_size={int(free * 0.8) // row:,} or less"
        )


def available_bytes(device: torch.device) -> int | None:
    """Memory free for new tensors on ``device`` (None where it cannot be read)."""
    if device.type == "cuda":
        return torch.cuda.mem_get_info(device)[0]
    try:
        with open("/proc/meminfo") as f:
            fields = dict(line.split(":", 1) for line in f)
        return int(fields["MemAvailable"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):
        return None


def _size(n: int) -> str:
    """Bytes in GB, or MB below one GB."""
    return f"{n / 1e9:.1f} GB" if n >= 1e9 else f"{n / 1e6:.1f} MB"
