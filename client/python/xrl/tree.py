"""A distilled tree's rules (GetRules' JSON document) as a nested dict that can act.

The document (core/explain/tree_export.h): {"format": "xrl.tree_rules", "version": 1, "env_id",
"criterion", "depth", "leaves", "feature_names", "action_names", "tree": NODE}. A split NODE has
"nodeid", "depth", "split" (feature name), "split_index", "split_condition" (threshold), "yes"
(node id taken when feature <= threshold), "no", "samples", "weighted_samples", "impurity",
"value" and "children" [yes node, no node]; a leaf has "leaf" (action) and "action_name".
"""
import json
import math
import struct

from xrl import errors

RULES_FORMAT = "xrl.tree_rules"
RULES_VERSION = 1
# Trees have at most depth 32 (TreeOptions.max_depth); anything much deeper is not a tree of xrld.
_MAX_DEPTH = 64


def _float32(x):
    """x rounded to the nearest float32, as the server reads an observation (ExplainRequest)."""
    value = float(x)
    if not math.isfinite(value):
        raise errors.InvalidArgument(f"observation value {value} is not finite")
    try:
        return struct.unpack("f", struct.pack("f", value))[0]
    except OverflowError:
        raise errors.InvalidArgument(
            f"observation value {value} is outside the float32 range") from None


class Tree(dict):
    """The rules document as a dict (json.loads of it), with `.predict(obs)`.

    An observation goes to the "yes" child when float32(x[split_index]) <= split_condition
    (compared as doubles), as the server's trees decide, so `.predict` agrees with Explain.
    """

    def __init__(self, document):
        super().__init__(document)
        if self.get("format") != RULES_FORMAT or self.get("version") != RULES_VERSION:
            raise errors.DataLoss(
                f"not tree rules ({RULES_FORMAT} version {RULES_VERSION}): format "
                f"{self.get('format')!r} version {self.get('version')!r}")
        if not isinstance(self.get("tree"), dict) or not isinstance(
                self.get("feature_names"), list) or not isinstance(self.get("action_names"), list):
            raise errors.DataLoss("tree rules without 'tree', 'feature_names' or 'action_names'")

    @classmethod
    def from_json(cls, text):
        """Parses GetRules' JSON content."""
        try:
            return cls(json.loads(text))
        except (ValueError, RecursionError) as e:
            raise errors.DataLoss(f"tree rules are not JSON: {e}") from None

    @property
    def env_id(self):
        return self["env_id"]

    @property
    def feature_names(self):
        return self["feature_names"]

    @property
    def action_names(self):
        return self["action_names"]

    def leaf(self, obs):
        """The leaf node (a dict) one observation reaches."""
        if isinstance(obs, (str, bytes)):
            raise errors.InvalidArgument("an observation is a sequence of numbers")
        x = [_float32(v) for v in obs]
        if len(x) != len(self.feature_names):
            raise errors.InvalidArgument(
                f"observation has {len(x)} values, {self.env_id} has {len(self.feature_names)}")
        node = self["tree"]
        for _ in range(_MAX_DEPTH + 1):
            if "leaf" in node:
                return node
            j = node["split_index"]
            if not isinstance(j, int) or not 0 <= j < len(x):
                raise errors.DataLoss(f"node {node.get('nodeid')}: split_index {j!r} out of range")
            want = node["yes"] if x[j] <= node["split_condition"] else node["no"]
            children = node.get("children") or []
            node = next((c for c in children if c.get("nodeid") == want), None)
            if node is None:
                raise errors.DataLoss(f"tree rules: child node {want} is missing")
        raise errors.DataLoss(f"tree rules deeper than {_MAX_DEPTH} levels")

    def predict(self, obs):
        """The action (an int) for one observation, or a list of actions for a sequence of them
        (a 2-D list, array or DataFrame's values)."""
        rows = obs.values if hasattr(obs, "values") and hasattr(obs, "columns") else obs
        first = next(iter(rows), None) if not isinstance(rows, (str, bytes)) else None
        if first is not None and hasattr(first, "__len__") and not isinstance(first, (str, bytes)):
            return [int(self.leaf(row)["leaf"]) for row in rows]
        return int(self.leaf(rows)["leaf"])

    def predict_name(self, obs):
        """The action's name for one observation ("push right")."""
        return self.leaf(obs)["action_name"]

    def nodes(self):
        """Every node (dicts), depth first, root first."""
        stack = [self["tree"]]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.get("children") or []))
