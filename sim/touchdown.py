"""Touchdown events: the motion's clock follows what the robot senses, not only the time.

The loop runs the motion (gait schedule, references, swing timing, plans) on a motion time that normally advances
with the real time. Around a ``flight`` segment it is re-timed:

- **in the air** (no foot senses contact and the flight has begun), each tick re-estimates the time left until the
  CoM comes down to the touchdown height (free fall from the measured height and vertical velocity,
  sim/ballistics.py) and sets the motion time so that the scheduled flight ends then. The next plan's touchdown
  constraint therefore sits where the robot will land. The clock never runs backwards: a flight that will last
  longer than scheduled pauses it.
- **early touchdown**: a foot senses contact while the CoM descends in a scheduled flight; the motion time jumps to
  the flight's end, and the landing starts now.
- **late touchdown**: the landing has begun on the clock but no foot senses contact yet and the CoM still falls;
  the clock holds at the landing's start, at most MAX_LATE.
- **early take-off**: in the push before a flight, after a foot has borne load in it, no foot senses contact while
  the CoM rises, at most MAX_EARLY_TAKEOFF before the flight on the clock; the motion time jumps to the flight's
  start, and the legs begin their flight swing now. (A1's feet left the ground 8-20 ms before the schedule's
  take-off; until then the stance torques of the plan's push went on, into legs in the air, and whipped them out:
  the reaction pitched the trunk at up to 1.65 rad/s before the flight.)

Contact is what a robot senses: the foot's normal force above CONTACT_FORCE_FRACTION of its share of the weight
(a foot force sensor; sim/contacts.py measures it from MuJoCo's contact forces).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from codegen.robot import RobotDescription
from hkd.abi import GRAVITY

from .ballistics import remaining_flight_time
from .gaits import Motion

CONTACT_FORCE_FRACTION = 0.1  # of m g / 4: a foot bears load (sensor noise and a grazing swing foot stay below)
MAX_LATE = 0.1  # s: the longest a landing waits for its touchdown
MAX_EARLY = 0.15  # s: a touchdown this much before the flight's end (on the clock) is a landing
MAX_RETIME = 0.1  # s: the largest shift of a flight's end by the ballistic estimate, each way
MAX_EARLY_TAKEOFF = 0.05  # s: feet off the ground this much before the flight's start (on the clock) are a take-off


def sensed_contact(robot: RobotDescription, normal_force: np.ndarray) -> np.ndarray:
    """(4,) 1 where the foot's normal force says it bears load."""
    return (normal_force > CONTACT_FORCE_FRACTION * robot.mass * GRAVITY / 4).astype(int)


@dataclass
class MotionClock:
    motion: Motion
    robot: RobotDescription
    ground: float = 0.0
    time: float = 0.0  # the motion time
    waited: float = 0.0  # s the current landing has waited for its touchdown
    loaded_segment: int = -1  # the segment in which a foot last sensed contact (a push's take-off must follow load)
    events: list[tuple[float, str, float]] = field(default_factory=list)  # (real time, kind, motion-time shift)

    def _flight(self, i: int) -> bool:
        return self.motion.segments[i].gait == "flight"

    def update(self, t: float, dt: float, body: np.ndarray, contact: np.ndarray) -> float:
        """Advance by dt at real time t with the measured body state (12,) and sensed contact (4,); the new motion
        time."""
        m = self.motion
        nominal = self.time + dt
        i = m.index(nominal)
        seg, start = m.segments[i], m.starts[i]
        new = nominal
        if self._flight(i):
            end = start + seg.duration
            falling = body[11] < 0
            if contact.any() and falling and end - nominal <= MAX_EARLY:
                new = end + 1e-6
                self._event(t, "early touchdown", new - nominal)
            elif not contact.any() and nominal - start > dt:
                z_land = self.ground + self.robot.standing_com_height + seg.touchdown_offset
                left = remaining_flight_time(float(body[5]), float(body[11]), z_land)
                target = end - float(np.clip(left, end - nominal - MAX_RETIME, end - nominal + MAX_RETIME))
                new = max(self.time, min(target, end - 1e-6))  # never backwards; the end waits for a contact
        elif self._early_takeoff(i, nominal, body, contact):
            new = start + seg.duration + 1e-6
            self._event(t, "early take-off", new - nominal)
        elif i > 0 and self._flight(i - 1) and nominal - start < 2 * dt + 1e-9:
            if not contact.any() and body[11] < 0 and self.waited < MAX_LATE:
                new = min(nominal, start + 1e-6)
                if self.waited == 0.0:
                    self._event(t, "late touchdown", new - nominal)
                self.waited += dt
        if i == 0 or not self._flight(i - 1):
            self.waited = 0.0
        if contact.any():
            self.loaded_segment = i
        self.time = new
        return new

    def _early_takeoff(self, i: int, nominal: float, body: np.ndarray, contact: np.ndarray) -> bool:
        """Segment i is the push of a flight, its feet have borne load (a bounce off a landing is not a take-off), the
        schedule has them in stance, and now none senses contact while the CoM rises, in the last MAX_EARLY_TAKEOFF."""
        m = self.motion
        if i + 1 >= len(m.segments) or not self._flight(i + 1) or self.loaded_segment != i:
            return False
        to_flight = m.starts[i] + m.segments[i].duration - nominal
        return (to_flight <= MAX_EARLY_TAKEOFF and not contact.any() and body[11] > 0
                and bool(m.contact(nominal).any()))

    def _event(self, t: float, kind: str, shift: float) -> None:
        self.events.append((t, kind, shift))
