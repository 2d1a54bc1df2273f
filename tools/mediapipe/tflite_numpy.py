"""Executes a TFLite graph of MediaPipe's face models directly with NumPy, in TFLite's own
NHWC layout, float64 internally: the independent reference the converted ONNX networks are
checked against (tests/data/mediapipe/, tests/core/landmarks/mediapipe_parity_test.cpp).

It shares nothing with the ONNX converter but the flatbuffer reader (tflite_model.py): no
layout change, no padding rewrite, TFLite's SAME padding computed per operator here.

Usage as a script: tflite_numpy.py MODEL.tflite INPUT.f32 OUTPUT_PREFIX
  INPUT.f32 holds the input tensor as raw little-endian float32 in NHWC order; each graph
  output is written to OUTPUT_PREFIX.<k>.txt (one value per line, %.6f).
"""
import sys

import numpy as np

from tflite_model import Model, same_pads


def _pad_same(x, kh, kw, sh, sw, dh=1, dw=1, value=0.0):
    top, bottom = same_pads(x.shape[1], kh, sh, dh)
    left, right = same_pads(x.shape[2], kw, sw, dw)
    return np.pad(x, ((0, 0), (top, bottom), (left, right), (0, 0)), constant_values=value)


def _windows(x, kh, kw, sh, sw, dh, dw):
    """All kh x kw windows of an NHWC tensor: [N, OH, OW, kh, kw, C] (a strided view)."""
    n, h, w, c = x.shape
    oh = (h - (kh - 1) * dh - 1) // sh + 1
    ow = (w - (kw - 1) * dw - 1) // sw + 1
    s = x.strides
    return np.lib.stride_tricks.as_strided(
        x, (n, oh, ow, kh, kw, c), (s[0], s[1] * sh, s[2] * sw, s[1] * dh, s[2] * dw, s[3]),
        writeable=False)


def _activation(x, name):
    if name is None:
        return x
    if name == "RELU":
        return np.maximum(x, 0)
    if name == "RELU6":
        return np.clip(x, 0, 6)
    raise ValueError(f"activation {name}")


def conv2d(x, w_ohwi, bias, o):
    kh, kw = w_ohwi.shape[1:3]
    if o["padding"] == "SAME":
        x = _pad_same(x, kh, kw, o["stride_h"], o["stride_w"], o["dilation_h"], o["dilation_w"])
    win = _windows(x, kh, kw, o["stride_h"], o["stride_w"], o["dilation_h"], o["dilation_w"])
    y = np.einsum("nyxhwc,ohwc->nyxo", win, w_ohwi, optimize=True) + bias
    return _activation(y, o["activation"])


def depthwise_conv2d(x, w_1hwc, bias, o):
    if o["depth_multiplier"] != 1:
        raise ValueError("depth_multiplier != 1")
    kh, kw = w_1hwc.shape[1:3]
    if o["padding"] == "SAME":
        x = _pad_same(x, kh, kw, o["stride_h"], o["stride_w"], o["dilation_h"], o["dilation_w"])
    win = _windows(x, kh, kw, o["stride_h"], o["stride_w"], o["dilation_h"], o["dilation_w"])
    y = np.einsum("nyxhwc,hwc->nyxc", win, w_1hwc[0], optimize=True) + bias
    return _activation(y, o["activation"])


def max_pool2d(x, o):
    kh, kw = o["filter_h"], o["filter_w"]
    if o["padding"] == "SAME":
        x = _pad_same(x, kh, kw, o["stride_h"], o["stride_w"], value=-np.inf)
    win = _windows(x, kh, kw, o["stride_h"], o["stride_w"], 1, 1)
    return _activation(win.max(axis=(3, 4)), o["activation"])


def run(model: Model, inputs):
    """inputs: one NHWC array per graph input. Returns the graph outputs (float32)."""
    values = {}
    for t in model.tensors:
        if t.data is not None:
            values[t.index] = t.data.astype(np.float64) if t.data.dtype.kind == "f" else t.data
    for i, x in zip(model.inputs, inputs):
        values[i] = np.asarray(x, np.float64).reshape(model.tensors[i].shape)
    for op in model.operators:
        a = [values[i] for i in op.inputs]
        o = op.options
        if op.name == "DEQUANTIZE":
            y = a[0].astype(np.float64)
        elif op.name == "CONV_2D":
            y = conv2d(a[0], a[1], a[2], o)
        elif op.name == "DEPTHWISE_CONV_2D":
            y = depthwise_conv2d(a[0], a[1], a[2], o)
        elif op.name == "MAX_POOL_2D":
            y = max_pool2d(a[0], o)
        elif op.name == "ADD":
            y = _activation(a[0] + a[1], o["activation"])
        elif op.name == "PRELU":
            y = np.where(a[0] >= 0, a[0], a[0] * a[1])
        elif op.name == "RELU":
            y = np.maximum(a[0], 0)
        elif op.name == "PAD":
            y = np.pad(a[0], [tuple(int(v) for v in p) for p in a[1]])
        elif op.name == "RESHAPE":
            y = a[0].reshape(model.tensors[op.outputs[0]].shape)
        elif op.name == "CONCATENATION":
            y = _activation(np.concatenate(a, axis=o["axis"]), o["activation"])
        else:
            raise ValueError(f"operator {op.name} is not implemented")
        expected = model.tensors[op.outputs[0]].shape
        if list(y.shape) != list(expected):
            raise ValueError(f"{op.name}: shape {list(y.shape)}, the graph says {expected}")
        values[op.outputs[0]] = y
    return [values[i].astype(np.float32) for i in model.outputs]


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    model = Model(open(argv[1], "rb").read())
    shape = model.tensors[model.inputs[0]].shape
    x = np.fromfile(argv[2], dtype="<f4").reshape(shape)
    for k, y in enumerate(run(model, [x])):
        np.savetxt(f"{argv[3]}.{k}.txt", y.reshape(-1), fmt="%.6f")


if __name__ == "__main__":
    main(sys.argv)
