"""Linear-ReLU stacks run forward and backward by hand: the SAC update's hot path without autograd.

A SAC update runs three small MLPs six times. Autograd records, dispatches and allocates per op,
and computes what SAC throws away; here each backward computes exactly the products the update
needs, writing weight gradients straight into the parameters' ``.grad`` buffers (which Adam then
reads), and only over the rows whose gradient is not zero. Every function runs under no_grad.
Matrix products run in the ``dtype`` asked for (float32, or bfloat16 as autocast would), weight
gradients are stored in the parameters' float32.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

import torch
from torch import nn
from torch.nn import functional as F


class Tape(NamedTuple):
    """What a forward pass keeps for its backward: each layer's input and weight, the output."""

    inputs: list[torch.Tensor]  # layer i's input: the stack input, then post-ReLU activations
    weights: list[torch.Tensor]  # layer i's weight in the compute dtype
    output: torch.Tensor


def linears(module: nn.Module) -> list[nn.Linear]:
    """The Linear layers of a module, in order."""
    return [m for m in module.modules() if isinstance(m, nn.Linear)]


def norms(module: nn.Module) -> list[nn.LayerNorm]:
    """The LayerNorm layers of a module, in order (one after each hidden Linear, or none)."""
    return [m for m in module.modules() if isinstance(m, nn.LayerNorm)]


def forward(
    layers: Sequence[nn.Linear],
    x: torch.Tensor,
    dtype: torch.dtype,
    relu_out: bool = False,
    norms: Sequence[nn.LayerNorm] = (),
) -> tuple[torch.Tensor, Tape]:
    """Linear layers with ReLU between them (and after the last with ``relu_out``); the tape.

    With ``norms`` (one per hidden layer), each hidden output is layer-normalised before its
    ReLU; the tape then serves autograd only, ``backward`` has no LayerNorm.
    """
    inputs, weights = [], []
    h = x.to(dtype)
    last = len(layers) - 1
    for i, layer in enumerate(layers):
        w = layer.weight.to(dtype)
        inputs.append(h)
        weights.append(w)
        h = torch.addmm(layer.bias.to(dtype), h, w.t())
        if norms and i < last:
            norm = norms[i]
            h = F.layer_norm(h, norm.normalized_shape, norm.weight.to(dtype), norm.bias.to(dtype))
        if i < last or relu_out:
            h.relu_()
    return h, Tape(inputs, weights, h)


def backward(
    layers: Sequence[nn.Linear],
    tape: Tape,
    grad_out: torch.Tensor,
    relu_out: bool = False,
    param_grads: bool = True,
    input_cols: slice | None = None,
) -> torch.Tensor | None:
    """Back-propagate ``grad_out`` (d loss / d output) through a forward's tape.

    With ``param_grads``, each layer's weight and bias gradients are written into ``.grad``
    (replacing what was there). With ``input_cols``, the gradient with respect to those columns
    of the stack's input is returned; otherwise the first layer's input gradient is skipped.
    """
    g = grad_out.to(tape.output.dtype)
    if relu_out:
        g = _through_relu(g, tape.output)
    for i in range(len(layers) - 1, -1, -1):
        layer, a, w = layers[i], tape.inputs[i], tape.weights[i]
        if param_grads:
            into_grad(layer.weight, torch.mm, g.t(), a)
            into_grad(layer.bias, torch.sum, g, 0)
        if i == 0:
            return None if input_cols is None else torch.mm(g, w[:, input_cols])
        g = _through_relu(torch.mm(g, w), a)
    return None


def select_rows(tape: Tape, rows: torch.Tensor | slice) -> Tape:
    """The tape of the same forward restricted to some batch rows (for a sparse backward).

    A slice of rows gives views, an index tensor copies.
    """
    take = (lambda a: a[rows]) if isinstance(rows, slice) else (lambda a: a.index_select(0, rows))
    return Tape([take(a) for a in tape.inputs], tape.weights, take(tape.output))


def _through_relu(grad: torch.Tensor, relu_output: torch.Tensor) -> torch.Tensor:
    """The gradient through a ReLU given its output: zero where the output is zero.

    ATen's own ReLU backward: one pass, several times faster on CPU than a boolean mask.
    """
    return torch.ops.aten.threshold_backward(grad, relu_output, 0.0)


def into_grad(param: nn.Parameter, op: Callable[..., torch.Tensor], *args) -> None:
    """``param.grad = op(*args)``, into the existing float32 buffer (no copy in float32)."""
    if param.grad is None:
        param.grad = torch.empty_like(param)
    if args[0].dtype == param.dtype:
        op(*args, out=param.grad)
    else:
        param.grad.copy_(op(*args))
