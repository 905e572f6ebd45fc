"""Loading a .pth.tar without letting it run code: torch.load(weights_only=True), and a fallback
for what torch 1.13's weights-only unpickler cannot parse.

torch 1.13 (Debian bookworm's python3-torch) restricts both the globals a checkpoint may name
and the pickle opcodes it may use, and its opcode list lacks BINFLOAT: any Python float in the file
(the official checkpoints' `best_prec`, every Adam `lr`, `betas` and `eps` in `optimizer_state`)
fails with "Unsupported operand 71". The fallback keeps the part that matters for safety, the
globals: it reads the file with torch's own readers and a pickle module whose Unpickler resolves
only the globals torch's weights-only loader allows (tensor and parameter rebuilders, storages,
dtypes, OrderedDict, Size). Every other opcode of the standard unpickler only builds plain data;
code can only be reached through find_class, and that refuses everything else (Python docs,
pickle, "Restricting Globals").

torch 1.13's torch.load ignores its `pickle_module` argument (it sets `pickle_module = pickle`
whenever weights_only is False), so the fallback calls the readers behind it directly:
torch.serialization._load (zip format, torch >= 1.6) and _legacy_load (older files). The tests
check that a payload in either format does not run.
"""

import collections
import pickle
import types

import torch


def _allowed_globals():
    try:
        from torch._weights_only_unpickler import _get_allowed_globals
        return dict(_get_allowed_globals())
    except ImportError:  # a torch without it: the same list, by hand
        allowed = {"collections.OrderedDict": collections.OrderedDict,
                   "torch.nn.parameter.Parameter": torch.nn.Parameter,
                   "torch.Size": torch.Size, "torch.Tensor": torch.Tensor}
        for f in (torch._utils._rebuild_parameter, torch._utils._rebuild_tensor,
                  torch._utils._rebuild_tensor_v2):
            allowed[f"torch._utils.{f.__name__}"] = f
        for t in (torch.float16, torch.float32, torch.float64, torch.int32, torch.int64):
            allowed[str(t)] = t
        for s in torch._storage_classes:
            allowed[f"{s.__module__}.{s.__name__}"] = s
        return allowed


class RestrictedUnpickler(pickle.Unpickler):
    def find_class(self, module, name):
        allowed = _allowed_globals()
        key = f"{module}.{name}"
        if key not in allowed:
            raise pickle.UnpicklingError(f"refused global {key}: not a tensor or plain data")
        return allowed[key]


def _restricted_load(file, **kwargs):
    return RestrictedUnpickler(file, **kwargs).load()


restricted_pickle = types.ModuleType("pvn3d_restricted_pickle")
restricted_pickle.Unpickler = RestrictedUnpickler
restricted_pickle.load = _restricted_load
restricted_pickle.UnpicklingError = pickle.UnpicklingError


def load(path):
    """The checkpoint's object, on the CPU; (object, note) where note says if the fallback ran.

    Raises pickle.UnpicklingError (or RuntimeError) when the file names anything but tensors and
    plain data.
    """
    try:
        return torch.load(path, map_location="cpu", weights_only=True), None
    except pickle.UnpicklingError as e:
        if "Unsupported operand" not in str(e):
            raise
    ser = torch.serialization
    with open(path, "rb") as f:
        if ser._is_zipfile(f):
            with ser._open_zipfile_reader(f) as zf:
                obj = ser._load(zf, "cpu", restricted_pickle, encoding="utf-8")
        else:
            obj = ser._legacy_load(f, "cpu", restricted_pickle, encoding="utf-8")
    return obj, ("loaded with the restricted unpickler: this torch's weights_only loader cannot "
                 "parse Python floats (torch 1.13)")
