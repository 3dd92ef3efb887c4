"""What the CLJM solver (`solver._Run`, of which this is a part) records of every accepted state and hands back: the
work of the loads, the stored energy, the through-height stress profiles at the stations and the Result. Units: N,
mm, MPa; energy and work in N·mm.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..result import Profile, Result

PROFILE_POINTS = 201
ENERGY_POINTS = 160  # heights at which σ is summed for the stored energy
RECORDED = ("theta", "x", "y", "N", "Q", "M", "y_s")  # the state's fields kept for every accepted step


class _Output:
    """The records and the result of a run (a part of `solver._Run`, whose attributes it uses)."""

    def _work_increment(self, old: dict, new: dict, old_alpha: float, alpha: float) -> float:
        """Work of the loads over a step from load factor `old_alpha` to `alpha` (trapezoidal), N·mm."""
        loads = self.problem.loads
        mean = 0.5 * (old_alpha + alpha)
        work = 0.0
        for k, (fx, fy) in self.point_work:
            work += fx * (new["x"][k] - old["x"][k]) + fy * (new["y"][k] - old["y"][k])
        work += loads.tip_moment * (new["theta"][-1] - old["theta"][-1])
        if self.q is not None:
            work += np.trapezoid(self.q[0] * (new["x"] - old["x"]) + self.q[1] * (new["y"] - old["y"]), self.s)
        return float(mean * work)

    def _record(self) -> None:
        st = self.state
        history = self.history
        for key in RECORDED:
            history[key].append(st[key])
        history["state"].append(self.form.section_state(st))
        self.load_factor.append(self.alpha)
        self.form.record(st, self.alpha)
        if self.energy:
            self.stored.append(self._stored_energy())

    def _stored_energy(self) -> float:
        """Elastic energy ∫∫ σ²/(2E)·b dy ds of the normal stresses (the interfaces store none), N·mm; σ is
        the branch origin's plus m times the virgin field of the increments divided by m."""
        st, origin, beam = self.state, self.branches[-1], self.problem.beam
        m = origin.m
        increments = [(st[k] - getattr(origin, k)) / m for k in ("N", "M", "kappa")]
        self.sigma = origin.sigma + m * self.form.sigma_field(self.heights, *increments, st["q_eff"])
        density = np.sum(self.sigma**2, axis=1) * beam.width * (beam.height / ENERGY_POINTS) / (2 * beam.youngs_modulus)
        return float(np.trapezoid(density, self.s))

    def _station_profiles(self, step: int) -> list[Profile]:
        """τ and σ through the height at every station for the current state: the origin's profile plus m times
        the virgin profile of the increments from the branch origin divided by m."""
        st, form, beam, origin = self.state, self.form, self.problem.beam, self.branches[-1]
        m, stations = origin.m, self.problem.stations
        increments = {k: (st[k] - getattr(origin, k)) / m for k in ("N", "Q", "M", "kappa")}
        station_q = [float(np.interp(x, self.s, st["q_eff"])) for x in stations]
        grids = []
        for q in station_q:
            ys = float(form.slip_boundary(q))
            grids.append(np.unique(np.concatenate((np.linspace(-beam.height / 2, beam.height / 2, PROFILE_POINTS),
                                                   [-ys, ys]))))
        sigmas, snapshot = form.normal_stress(self.s, stations, grids, increments["N"], increments["M"],
                                              increments["kappa"], st["y_s"], station_q)
        if snapshot:
            self.snapshots[step] = snapshot
        out = []
        for station, y, sigma in zip(stations, grids, sigmas, strict=True):
            dq = float(np.interp(station, self.s, increments["Q"]))
            tau = m * form.shear_stress(dq, y)
            sigma = m * sigma
            if station in origin.profiles:
                y0, tau0, sigma0 = origin.profiles[station]
                tau, sigma = tau + np.interp(y, y0, tau0), sigma + np.interp(y, y0, sigma0)
            out.append(Profile(step, float(station), self.alpha, y, tau, sigma))
        return out

    def _force(self, step: int) -> str:
        """'load factor α (load F N)' of a recorded step, for messages."""
        alpha = self.load_factor[step]
        force = float(np.hypot(*self.problem.total_load))
        return f"load factor {alpha:.4g}" + (f" (load {alpha * force:.4g} N)" if force else "")

    def _first_slip(self) -> float:
        """The load (N) at which the first interface slips: the formulation's first onset shear over the largest
        |Q| per unit load factor (with the elastic redundants; on the initial shape), times the load; inf when no
        load makes a shear force (a tip moment alone: no interface ever slips)."""
        if self.unit_shear == 0:
            return float("inf")
        return self.form.first_onset / self.unit_shear * float(np.hypot(*self.problem.total_load))

    def _full_slip(self) -> float:
        """The load (N) at which the most loaded section slips through (the formulation's full-slip shear, Eq. 6
        for the paper's), like `_first_slip`."""
        if self.unit_shear == 0:
            return float("inf")
        full = self.form.extras.get("q_full", self.form.q_max)
        return full / self.unit_shear * float(np.hypot(*self.problem.total_load))

    def result(self, run_time: float) -> Result:
        fields = {k: np.concatenate(v).reshape(len(v), -1) for k, v in self.history.items()}  # one copy each
        flags, extras = self.form.review(fields, self._force)
        extras.update(self.form.extras, full_slip=self._full_slip(), snapshots=self.snapshots,
                      external_work=np.array(self.work))
        dissipated = None
        if self.energy:
            extras["stored_energy"] = np.array(self.stored)
            dissipated = extras["external_work"] - extras["stored_energy"]
        return Result(
            model=self.options.label, problem=self.problem, s=self.s, load_factor=np.array(self.load_factor),
            tip_dx=fields["x"][:, -1] - self.x0[-1], tip_dy=fields["y"][:, -1] - self.y0[-1], fields=fields,
            profiles=self.profiles, q_slip=self.form.q_slip, q_max=self.form.q_max, first_slip=self._first_slip(),
            dissipated=dissipated,
            extras=extras, flags=flags,
            info=dict(run_time_s=run_time, options=dataclasses.asdict(self.options),
                      accepted_steps=len(self.load_factor) - 1, trial_steps=self.trials,
                      evaluations=self.evaluations, newton_steps=self.newton_steps),
        )
