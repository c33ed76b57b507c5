"""Environments and explanations as the client returns them: the typed message under `.message`,
names and plain values as properties, `.to_dict()` like Job's."""
from xrl import _messages


class _Wrapped:
    """A message with friendly reads; any other field of the message reads through."""

    def __init__(self, message):
        self.message = message

    def __getattr__(self, name):
        # Only called for names this class does not define: the message's own fields and methods
        # (e.WhichOneof("model"), e.tree.leaf_node).
        if name == "message":
            raise AttributeError(name)
        return getattr(self.message, name)

    def to_dict(self):
        """The message as a dict of Python values (proto field names, enums by name; see
        xrl.to_dict)."""
        return _messages.to_dict(self.message)

    def __eq__(self, other):
        return isinstance(other, type(self)) and other.message == self.message

    def __hash__(self):
        return hash(self.message.SerializeToString(deterministic=True))


class Env(_Wrapped):
    """One registered environment (xrl.v1.EnvironmentSpec under `.message`)."""

    @property
    def id(self):
        return self.message.id

    @property
    def observation_names(self):
        """Each observation feature's name, in order ("Cart Position", ...)."""
        return list(self.message.observation_names)

    @property
    def action_names(self):
        """Each discrete action's name by index; for a Box action space each component's."""
        return list(self.message.action_names)

    @property
    def continuous(self):
        """True for a Box (real-valued) action space."""
        return self.message.HasField("action_space")

    @property
    def num_actions(self):
        """Discrete actions 0 .. num_actions-1; 0 for a continuous-action environment."""
        return self.message.num_actions

    @property
    def max_episode_steps(self):
        return self.message.max_episode_steps

    @property
    def reward_threshold(self):
        """The mean return that counts as solved, or None (Pendulum-v1 has none)."""
        return self.message.reward_threshold if self.message.HasField("reward_threshold") else None

    def __repr__(self):
        kind = "continuous" if self.continuous else f"{self.num_actions} actions"
        return f"Env(id={self.id!r}, {len(self.observation_names)} features, {kind})"


class Explanation(_Wrapped):
    """Why a model chose its action in one state (xrl.v1.Explanation under `.message`)."""

    @property
    def action(self):
        """The chosen action's index (discrete actions)."""
        return self.message.action

    @property
    def action_name(self):
        return self.message.action_name

    @property
    def features(self):
        """The state explained, as {feature name: value} (`.observation` is the message's list)."""
        return {f.name: f.value for f in self.message.observation}

    @property
    def model(self):
        """Which model explained it: "tree", "logreg", "teacher", ... (the message's oneof)."""
        return self.message.WhichOneof("model")

    @property
    def path(self):
        """A tree's decision path, one readable step per split ("Pole Angle <= 0.02"); [] for
        other models."""
        if self.model != "tree":
            return []
        return [step.text for step in self.message.tree.path]

    def __str__(self):
        lines = [f"action {self.action}: {self.action_name}"]
        lines += [f"  {step}" for step in self.path]
        for c in self.message.counterfactuals:
            lines.append(f"  if {c.name} were {c.value:.6g}: {c.action_name}")
        return "\n".join(lines)

    def __repr__(self):
        return f"Explanation(action={self.action!r}, action_name={self.action_name!r}, model={self.model!r})"
