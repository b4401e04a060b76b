"""Train (or, for pretrained / demonstrations, evaluate) one method on one object.

    python -m resprect_agent.train --method resprect --obj mustard_bottle --base base.pt

Writes to --out: config.json, metrics.csv, tensorboard/, success_rate.png, checkpoints/last.pt
(and previous.pt, the checkpoint before it) and, for the SAC methods that train,
checkpoints/best.pt: the policy of the best evaluation (Stable-Baselines3's EvalCallback best model,
ranked by success rate, then mean return; the earlier of equals). The evaluation seeds choose it,
so judge it on others.
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from asset_convert.atomic import write_bytes

from resprect_agent.bases import DEFAULT as DEFAULT_BASE
from resprect_agent.bases import base_path
from resprect_agent.config import (
    PRESETS,
    Config,
    describe,
    from_dict,
    load_config,
    to_dict,
    with_values,
)
from resprect_agent.core.checkpoint import (
    BEST,
    LAST,
    PREVIOUS,
    BaseActor,
    Checkpoint,
    PPOCheckpoint,
    Run,
    Spaces,
    load_checkpoint,
    load_resumable,
    set_rng_states,
)
from resprect_agent.core.evaluate import evaluate
from resprect_agent.core.flatten import ObsFlattener
from resprect_agent.core.loop import Trainer, run_training
from resprect_agent.core.metrics import MetricsLog
from resprect_agent.core.sac import resolve_device, resolve_threads
from resprect_agent.env_factory import FEATURES, EnvSpec, make_env
from resprect_agent.errors import CheckpointError, ConfigError, ResprectError
from resprect_agent.methods import METHODS, Context, Method, get_method
from resprect_agent.methods.ppo import PPOMethod, train_ppo

SHIPPED_README = "resprect_agent/bases/README.md"


def parser() -> argparse.ArgumentParser:
    """The command line of ``python -m resprect_agent.train``."""
    p = argparse.ArgumentParser(
        prog="python -m resprect_agent.train",
        description=__doc__.split("\n")[0],
        epilog="config keys for --set KEY=VALUE (the paper preset's value, what it does):\n"
        + describe(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--method", required=True, help=f"one of: {', '.join(METHODS)}")
    p.add_argument("--obj", help="object name, comma list or named set (the env's obj=)")
    p.add_argument("--env", default="ICubGrasp-v0", help="registered env id (default ICubGrasp-v0)")
    p.add_argument(
        "--base",
        help="base policy of residual, resprect, finetune, pretrained: a checkpoint, a run folder "
        "or a shipped base's name (default: procedural)",
    )
    p.add_argument("--total-timesteps", type=int, help="overrides the config's total_timesteps")
    p.add_argument(
        "--preset",
        help=f"config preset: {', '.join(PRESETS)} (default: paper where torch sees a CUDA GPU, "
        "else cpu)",
    )
    p.add_argument("--config", type=Path, help="TOML or JSON file of config values")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="config override"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the run (default 0)")
    p.add_argument("--out", type=Path, help="output folder (default runs/METHOD-OBJ-SEED)")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoints/last.pt")
    p.add_argument(
        "--overwrite", action="store_true", help="replace the run already in OUT (else refused)"
    )
    p.add_argument("--device", help="overrides the config's device (cpu, cuda, auto)")
    p.add_argument("--max-episode-steps", type=int, help="cap episodes (default: the env's)")
    p.add_argument("--features", choices=FEATURES, default="none", help="visual features (pixels)")
    p.add_argument("--weights", help="weights file of the visual encoder")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def resolve_config(args: argparse.Namespace) -> Config:
    """Preset (``default_preset()`` when none is given), file, --set, then the dedicated flags."""
    config = load_config(args.preset or default_preset(), args.config, args.set)
    flags = {"total_timesteps": args.total_timesteps, "device": args.device}
    return with_values(config, {k: v for k, v in flags.items() if v is not None}, "command line")


def default_preset() -> str:
    """``paper`` where torch sees a CUDA GPU, else ``cpu``: the paper's 2x2048 networks and 1M
    steps would take about two days on a CPU (``estimated_seconds``)."""
    return "paper" if torch.cuda.is_available() else "cpu"


# README "Agents" and "Speed", measured on the project's shared 2-core Xeon VM, CPU only: G-PAYN
# at the cpu preset trains at 64 env steps/s on one core, with one 2x256 SAC update per env step
# (122-172 updates/s at 2 threads: ~147); a 2x2048 update on the state runs at 5.9-6.6/s
UPDATE_S = {(256, 256): 1 / 147, (2048, 2048): 1 / 6.2}  # seconds of one update, by hidden_sizes
STEP_S = 1 / 64 - UPDATE_S[256, 256]  # seconds of a training env step besides its updates
GPAYN_SETUP_S = 7 * 60  # G-PAYN's demonstrations and pre-training at the cpu preset (README)


def estimated_seconds(config: Config, device: torch.device, features: str) -> float | None:
    """Wall time of a run's env steps estimated from the measured figures above (the env step,
    then ``gradient_steps / train_freq`` updates per step): 26 min for the cpu preset, 47 h for
    the paper preset on the CPU. None where nothing was measured: a GPU, visual features, other
    network widths. A figure of one machine: its load moves it by a factor of 2 or more."""
    if device.type != "cpu" or features != "none" or config.hidden_sizes not in UPDATE_S:
        return None
    updates = config.gradient_steps / config.train_freq
    return config.total_timesteps * (STEP_S + updates * UPDATE_S[config.hidden_sizes])


def plan_line(preset: str | None, config: Config, device: torch.device, features: str) -> str:
    """The first line of a new training run: the preset (why, when picked) and its wall time."""
    name, why = preset or default_preset(), ""
    if preset is None and name == "paper":
        why = " (no --preset given: a CUDA GPU is here)"
    elif preset is None:
        why = " (no --preset given: no CUDA GPU here; --preset paper for the paper's settings)"
    seconds = estimated_seconds(config, device, features)
    if seconds is None:
        estimate = "no wall-time estimate: no rate was measured for this device and network"
    else:
        rate = config.total_timesteps / seconds
        estimate = (
            f"about {duration_text(seconds)} at ~{rate:.0f} env steps/s, an estimate from the "
            "rates measured on a 2-core CPU (README)"
        )
    return (
        f"preset {name}{why}: {config.total_timesteps:,} env steps, {estimate}; "
        "the progress bar shows this machine's rate"
    )


def duration_text(seconds: float) -> str:
    """Seconds as a person reads them: 45 s, 26 min, 47 h."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 3600 else f"{seconds / 3600:.0f} h"


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def run_meta(
    method: Method,
    config: Config,
    spec: EnvSpec,
    flatten: ObsFlattener,
    env: gym.Env,
    base: BaseActor | None,
) -> Run:
    """What every checkpoint of the run records: what was trained, how, on which spaces."""
    return Run(
        method=method.name,
        config=to_dict(config),
        env_spec=spec.to_dict(),
        spaces=Spaces.of(flatten, env.action_space),
        base=base,
    )


def train(
    args: argparse.Namespace, on_checkpoint: Callable[[int, float], None] | None = None
) -> Path:
    """Run the command; returns the output folder. ``on_checkpoint(step, wall_time)`` is called
    after each checkpoint is written (the grid's progress lines)."""
    method = get_method(args.method)
    method.check_installed()
    out = (
        args.out
        or Path("runs") / f"{method.name}-{(args.obj or args.env).replace(',', '+')}-{args.seed}"
    )
    last = out / LAST
    resumed = None
    if check_arguments(args, method, out):
        resumed, note = load_resumable(out)
        if note:
            print(note, file=sys.stderr)
    if resumed is not None:
        if resumed.method != method.name:
            raise ConfigError(
                f"{last} was written by method {resumed.method!r}, not {method.name!r}"
            )
        config = from_dict(resumed.config, str(last))
        if args.total_timesteps is not None:  # the one setting a resumed run may change
            config = with_values(config, {"total_timesteps": args.total_timesteps}, "--resume")
        base = resumed.base
    else:
        config = resolve_config(args)
        if method.needs_base and args.base is None:
            print(f"no --base given: the shipped base {DEFAULT_BASE!r} ({SHIPPED_README})")
        base = Checkpoint.load(base_path(args.base or DEFAULT_BASE)) if method.needs_base else None
    if isinstance(method, PPOMethod) and config.object_pose_obs:
        raise ConfigError(
            "object_pose_obs is for the SAC methods: ppo's policy never sees the pose; "
            "use --set ppo_privileged_critic=true to give it to ppo's critic"
        )
    spec = EnvSpec(
        args.env, args.obj, args.max_episode_steps, args.features, args.weights,
        config.hand_frame_obs, config.ik_failure, config.grasp_planner, config.vgn_weights or None,
        config.object_pose_obs, config.elapsed_obs,
    )  # fmt: skip
    seed_everything(args.seed)
    device = resolve_device(config.device)
    if resumed is None and method.trains and not isinstance(method, PPOMethod):
        line = plan_line(args.preset, config, device, args.features)
        if method.name == "gpayn":  # the demonstrations and pre-training come first
            line += (
                f"; first {config.gpayn_demo_transitions:,} demonstration steps and "
                f"2 x {config.gpayn_pretrain_steps:,} pre-training updates "
                f"({duration_text(GPAYN_SETUP_S)} at the cpu preset on a loaded 2-core CPU)"
            )
        print(line, flush=True)
    torch.set_num_threads(resolve_threads(config.torch_threads, config.hidden_sizes, device))
    ctx = Context(
        config,
        device,
        args.seed,
        lambda obj: make_env(spec, obj, str(device)),
        base,
        progress=not args.no_progress,
    )
    eval_env = method.wrap_env(make_env(spec, None, str(device)), ctx)
    env = method.wrap_env(make_env(spec, None, str(device)), ctx) if method.trains else None
    if resumed is None:
        method.check_base(ctx)
    # the folder is written only now that the config, base and envs are known to be good
    if args.overwrite and out.is_dir():
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    write_bytes(
        out / "config.json",
        json.dumps(
            {"method": method.name, "seed": args.seed, "env": spec.to_dict(), **to_dict(config)},
            indent=2,
        ).encode(),
    )
    for name in (LAST.name, BEST.name):  # temporary files of a run killed while saving
        for stale in last.parent.glob(f".{name}.*.tmp"):
            stale.unlink()
    hparams = {"method": method.name, "seed": args.seed, "obj": args.obj, **to_dict(config)}
    if env is None:
        evaluate_only(method, eval_env, ctx, MetricsLog(out, hparams))
        return out
    if isinstance(method, PPOMethod):  # rsl_rl's runner steps a vector env of its own
        assert resumed is None or isinstance(resumed, PPOCheckpoint)  # its method is ppo
        run = run_meta(method, config, spec, ObsFlattener(env.observation_space), env, None)
        env.close()
        log = MetricsLog(out, hparams, resume_step=resumed.step if resumed else None)
        train_ppo(out, ctx, spec, eval_env, log, run, resumed, on_checkpoint)
        log.close()
        return out
    env.action_space.seed(args.seed)

    flatten = ObsFlattener(env.observation_space)
    agent = method.make_agent(flatten, env, ctx)
    buffer = method.make_buffer(ctx, flatten.dim, env.action_space.shape[0])
    burn_in = config.critic_burn_in if method.needs_base else 0  # from a base's critics only
    trainer = Trainer(agent, env, buffer, flatten, config, burn_in)
    run = run_meta(
        method, config, spec, flatten, env, base if resumed else method.base_record(env, ctx)
    )
    wall = 0.0
    if resumed is not None:
        assert isinstance(resumed, Checkpoint)  # a SAC method's (its method was checked)
        resumed.load_agent(agent)
        if resumed.buffer is not None:
            buffer.load_state_dict(resumed.buffer)
        trainer.load_state_dict(resumed.trainer)
        resume_best(trainer, resumed.trainer, out / BEST)
        wall = resumed.wall_time
        env.reset(seed=args.seed)  # creates the env's generator, then its saved state replaces it
        set_rng_states(resumed.rng, env)
        print(f"resuming {out} at step {trainer.step} of {config.total_timesteps}")
    else:
        method.warm_start(agent, flatten, env, ctx)
        method.before_training(trainer, ctx)
        trainer.reset(seed=args.seed)

    def save(wall_time: float) -> None:
        kept = buffer if config.save_buffer else None
        checkpoint = Checkpoint.of(run, agent, kept, trainer.state_dict(), wall_time, env)
        checkpoint.save(last, out / PREVIOUS)
        if on_checkpoint is not None:
            on_checkpoint(trainer.step, wall_time)

    def save_best(wall_time: float) -> None:
        Checkpoint.of(run, agent, None, trainer.state_dict(), wall_time, env).save(out / BEST)

    log = MetricsLog(out, hparams, resume_step=trainer.step if resumed else None)
    policy = lambda obs: agent.act(flatten(obs), deterministic=True)  # noqa: E731
    run_training(
        trainer,
        lambda: evaluate(eval_env, policy, config.eval_episodes, config.eval_seed),
        log,
        save,
        wall_offset=wall,
        progress=not args.no_progress,
        save_best=save_best,
    )
    log.close()
    if trainer.best is not None:
        success, mean_return = trainer.best
        print(
            f"best evaluation: success {success:.2f}, return {mean_return:.1f} at step "
            f"{trainer.best_step:,} ({out / BEST})"
        )
    return out


def resume_best(trainer: Trainer, resumed: dict, path: Path) -> None:
    """The best evaluation so far for a run resumed from trainer state `resumed`: best.pt's
    where it records one after that checkpoint (written before the run was killed), else the
    checkpoint's own."""
    if "best" not in resumed:  # written before best.pt existed
        print(f"note: {path} covers the evaluations from step {trainer.step} on", file=sys.stderr)
    try:
        state = load_checkpoint(path).trainer if path.is_file() else None
    except CheckpointError as err:
        print(f"note: {err}; {path} is written again at the next evaluation", file=sys.stderr)
        trainer.best = None
        return
    if state is not None and state["step"] > trainer.step:
        trainer.take_best(state)


def check_arguments(args: argparse.Namespace, method: Method, out: Path) -> bool:
    """Whether to resume. Flags the method ignores get a note (sweeps pass one set of flags to
    every method); an output folder already holding a run is refused before any work."""
    ignored = []
    if args.base is not None and not method.needs_base:
        ignored.append("--base")
    if not method.trains:
        given = {"--total-timesteps": args.total_timesteps is not None, "--resume": args.resume}
        ignored += [flag for flag, on in given.items() if on]
    if ignored:
        print(f"note: method {method.name} ignores {', '.join(ignored)}", file=sys.stderr)
    resume = args.resume and method.trains
    if resume and args.overwrite:
        raise ConfigError("--resume continues the run in --out, --overwrite replaces it: pick one")
    used = (out / "config.json").is_file()
    if used and not (resume or args.overwrite):
        raise ConfigError(
            f"{out} already holds a run; add --resume to continue it, --overwrite to replace it, "
            "or give another --out"
        )
    if args.overwrite and out.is_dir() and not used:
        raise ConfigError(f"--overwrite replaces run folders only; {out} has no config.json")
    return resume


def evaluate_only(method: Method, env: gym.Env, ctx: Context, log: MetricsLog) -> None:
    """Evaluation-only methods: ``eval_only_episodes`` seeded episodes as one metrics row."""
    policy, on_reset = method.eval_policy(env, ctx)
    result = evaluate(env, policy, ctx.config.eval_only_episodes, ctx.config.eval_seed, on_reset)
    log.evaluation(0, result, 0.0, float("nan"))
    log.close()
    print(
        f"{method.name}: success rate {result.success_rate:.3f} "
        f"over {len(result.returns)} episodes, "
        f"mean return {result.mean_return:.2f}, mean length {result.mean_length:.1f}"
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point; bad input exits with status 2 and one line on stderr."""
    from icub_grasp_env.errors import IcubGraspError

    args = parser().parse_args(argv)
    try:
        out = train(args)
    except (ResprectError, IcubGraspError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
