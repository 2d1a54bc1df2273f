"""A small reader of TFLite flatbuffers: just what MediaPipe's face models need.

Field slots follow tensorflow/lite/schema/schema.fbs (namespace tflite, file identifier
"TFL3"). A table field k lives at vtable offset 4 + 2k; a union takes two slots (the type
byte, then the offset). Only the operators of face_landmark.tflite and
face_detection_short_range.tflite are described; anything else is reported by name so a
conversion fails loudly instead of guessing.
"""
import struct

import numpy as np
from flatbuffers import encode, number_types as N
from flatbuffers.table import Table

# BuiltinOperator values (schema.fbs).
BUILTIN_NAMES = {0: "ADD", 2: "CONCATENATION", 3: "CONV_2D", 4: "DEPTHWISE_CONV_2D",
                 6: "DEQUANTIZE", 17: "MAX_POOL_2D", 19: "RELU", 22: "RESHAPE", 34: "PAD",
                 54: "PRELU"}
# TensorType values and their NumPy types.
TENSOR_TYPES = {0: np.float32, 1: np.float16, 2: np.int32, 3: np.uint8, 4: np.int64}
# ActivationFunctionType values.
ACTIVATIONS = {0: None, 1: "RELU", 3: "RELU6"}
PADDINGS = {0: "SAME", 1: "VALID"}


class _T:
    """A flatbuffers table with typed accessors by field number."""

    def __init__(self, buf, pos):
        self.t = Table(buf, pos)

    def _off(self, field):
        return self.t.Offset(4 + 2 * field)

    def scalar(self, field, flags, default=0):
        o = self._off(field)
        return self.t.Get(flags, o + self.t.Pos) if o else default

    def table(self, field):
        o = self._off(field)
        return _T(self.t.Bytes, self.t.Indirect(o + self.t.Pos)) if o else None

    def string(self, field):
        o = self._off(field)
        return self.t.String(o + self.t.Pos).decode() if o else ""

    def vector_len(self, field):
        o = self._off(field)
        return self.t.VectorLen(o) if o else 0

    def tables(self, field):
        o = self._off(field)
        if not o:
            return []
        start, n = self.t.Vector(o), self.t.VectorLen(o)
        return [_T(self.t.Bytes, self.t.Indirect(start + 4 * i)) for i in range(n)]

    def numbers(self, field, dtype):
        o = self._off(field)
        if not o:
            return np.zeros(0, dtype)
        start, n = self.t.Vector(o), self.t.VectorLen(o)
        return np.frombuffer(self.t.Bytes, dtype=dtype, count=n, offset=start).copy()


class Tensor:
    def __init__(self, index, name, shape, dtype, data):
        self.index, self.name, self.shape, self.dtype, self.data = index, name, shape, dtype, data

    def __repr__(self):
        return f"Tensor({self.index} {self.name!r} {self.shape} {np.dtype(self.dtype).name})"


class Operator:
    def __init__(self, name, inputs, outputs, options):
        self.name, self.inputs, self.outputs, self.options = name, inputs, outputs, options


def _options(name, opt):
    """The builtin options of one operator as a dict (schema.fbs *Options tables)."""
    if opt is None:
        return {}
    i32, i8 = N.Int32Flags, N.Int8Flags
    if name == "CONV_2D":
        return dict(padding=PADDINGS[opt.scalar(0, i8)], stride_w=opt.scalar(1, i32),
                    stride_h=opt.scalar(2, i32), activation=ACTIVATIONS[opt.scalar(3, i8)],
                    dilation_w=opt.scalar(4, i32, 1), dilation_h=opt.scalar(5, i32, 1))
    if name == "DEPTHWISE_CONV_2D":
        return dict(padding=PADDINGS[opt.scalar(0, i8)], stride_w=opt.scalar(1, i32),
                    stride_h=opt.scalar(2, i32), depth_multiplier=opt.scalar(3, i32),
                    activation=ACTIVATIONS[opt.scalar(4, i8)],
                    dilation_w=opt.scalar(5, i32, 1), dilation_h=opt.scalar(6, i32, 1))
    if name == "MAX_POOL_2D":
        return dict(padding=PADDINGS[opt.scalar(0, i8)], stride_w=opt.scalar(1, i32),
                    stride_h=opt.scalar(2, i32), filter_w=opt.scalar(3, i32),
                    filter_h=opt.scalar(4, i32), activation=ACTIVATIONS[opt.scalar(5, i8)])
    if name == "ADD":
        return dict(activation=ACTIVATIONS[opt.scalar(0, i8)])
    if name == "CONCATENATION":
        return dict(axis=opt.scalar(0, i32), activation=ACTIVATIONS[opt.scalar(1, i8)])
    if name == "RESHAPE":
        return dict(new_shape=[int(v) for v in opt.numbers(0, np.int32)])
    return {}


class Model:
    """The first subgraph of a .tflite file: tensors (constants with their data), operators
    in execution order, graph inputs and outputs."""

    def __init__(self, data: bytes):
        if data[4:8] != b"TFL3":
            raise ValueError("not a TFLite flatbuffer (no TFL3 identifier)")
        buf = bytearray(data)
        root = _T(buf, encode.Get(N.UOffsetTFlags.packer_type, buf, 0))
        self.version = root.scalar(0, N.Uint32Flags)
        codes = []
        for oc in root.tables(1):
            deprecated = oc.scalar(0, N.Int8Flags)
            builtin = oc.scalar(3, N.Int32Flags)
            code = max(deprecated, builtin)
            if code == 32:  # CUSTOM
                raise ValueError(f"custom operator {oc.string(1)!r} is not supported")
            if code not in BUILTIN_NAMES:
                raise ValueError(f"builtin operator {code} is not supported")
            codes.append(BUILTIN_NAMES[code])
        buffers = [b.numbers(0, np.uint8) for b in root.tables(4)]
        subgraphs = root.tables(2)
        if len(subgraphs) != 1:
            raise ValueError(f"expected one subgraph, found {len(subgraphs)}")
        sg = subgraphs[0]
        self.tensors = []
        for i, t in enumerate(sg.tables(0)):
            shape = [int(v) for v in t.numbers(0, np.int32)]
            ttype = t.scalar(1, N.Int8Flags)
            if ttype not in TENSOR_TYPES:
                raise ValueError(f"tensor {i}: type {ttype} is not supported")
            dtype = TENSOR_TYPES[ttype]
            raw = buffers[t.scalar(2, N.Uint32Flags)]
            data_ = None
            if raw.size:
                data_ = np.frombuffer(raw.tobytes(), dtype=dtype).reshape(shape)
            self.tensors.append(Tensor(i, t.string(3), shape, dtype, data_))
        self.inputs = [int(v) for v in sg.numbers(1, np.int32)]
        self.outputs = [int(v) for v in sg.numbers(2, np.int32)]
        self.operators = []
        for op in sg.tables(3):
            name = codes[op.scalar(0, N.Uint32Flags)]
            self.operators.append(Operator(
                name, [int(v) for v in op.numbers(1, np.int32)],
                [int(v) for v in op.numbers(2, np.int32)], _options(name, op.table(4))))

    def op_counts(self):
        counts = {}
        for op in self.operators:
            counts[op.name] = counts.get(op.name, 0) + 1
        return counts


def same_pads(in_size, kernel, stride, dilation=1):
    """TFLite's SAME padding along one axis: (before, after); an odd total puts the extra
    row or column after (bottom / right)."""
    out = (in_size + stride - 1) // stride
    effective = (kernel - 1) * dilation + 1
    total = max((out - 1) * stride + effective - in_size, 0)
    return total // 2, total - total // 2
