"""Converts MediaPipe's face networks from TFLite to ONNX for OpenCV DNN.

Usage: tflite_to_onnx.py MODEL.tflite OUT.onnx

The graph is rewritten operator by operator, from NHWC to NCHW:
  - activations: NHWC -> NCHW (the graph input becomes 1x3xHxW);
  - DEQUANTIZE of float16 constants is folded: the weights are stored as float32;
  - CONV_2D weights OHWI -> OIHW; DEPTHWISE_CONV_2D weights 1HWC -> C1HW with group = C;
  - PRELU slopes [1,1,C] -> [C,1,1];
  - TFLite SAME padding -> explicit pads (an odd total puts the extra row / column at the
    bottom / right, as TFLite does);
  - PAD paddings from NHWC to NCHW order;
  - RESHAPE of a 4D activation: transposed back to NHWC first, so the flattening order is
    TFLite's; CONCATENATION axes follow the layout of their inputs.
Fused activations become a separate Relu / Clip. The 4D graph outputs stay NCHW (for
face_landmark: 1x1404x1x1 and 1x1x1x1, the same memory order as TFLite's 1x1x1xN).
"""
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from tflite_model import Model, same_pads

NHWC_TO_NCHW_AXIS = {0: 0, 1: 2, 2: 3, 3: 1}


class Converter:
    def __init__(self, model: Model):
        self.m = model
        self.nodes, self.inits = [], []
        self.consts = {}   # tensor index -> float32 / int32 array (original layout)
        self.nchw = set()  # tensor indices whose ONNX value is NCHW
        self.names = {}
        for t in model.tensors:
            if t.data is not None:
                self.consts[t.index] = t.data
        # Graph inputs and outputs keep their TFLite names.
        for i in list(model.inputs) + list(model.outputs):
            self.names[i] = model.tensors[i].name

    def name(self, i):
        return self.names.setdefault(i, f"t{i}_{self.m.tensors[i].name}".replace("/", "_"))

    def init(self, label, array):
        n = f"c{len(self.inits)}_{label}"
        self.inits.append(numpy_helper.from_array(np.ascontiguousarray(array), n))
        return n

    def const(self, i, dtype=np.float32):
        if i not in self.consts:
            raise ValueError(f"tensor {self.m.tensors[i]} must be constant")
        return self.consts[i].astype(dtype)

    def node(self, op, inputs, outputs, **attrs):
        self.nodes.append(helper.make_node(op, inputs, outputs, name=f"n{len(self.nodes)}_{op}",
                                           **attrs))

    def activated(self, op, inputs, out, activation, **attrs):
        """op writing tensor `out`, followed by its fused activation if any."""
        final = self.name(out)
        if activation is None:
            self.node(op, inputs, [final], **attrs)
            return
        raw = final + "_pre"
        self.node(op, inputs, [raw], **attrs)
        if activation == "RELU":
            self.node("Relu", [raw], [final])
        elif activation == "RELU6":
            self.node("Clip", [raw, self.init("lo", np.float32(0)), self.init("hi", np.float32(6))],
                      [final])
        else:
            raise ValueError(f"activation {activation}")

    def spatial_pads(self, x, kh, kw, o):
        shape = self.m.tensors[x].shape  # NHWC
        if o["padding"] == "VALID":
            return [0, 0, 0, 0]
        top, bottom = same_pads(shape[1], kh, o["stride_h"], o.get("dilation_h", 1))
        left, right = same_pads(shape[2], kw, o["stride_w"], o.get("dilation_w", 1))
        return [top, left, bottom, right]

    def require_nchw(self, i):
        if i not in self.nchw:
            raise ValueError(f"{self.m.tensors[i]} is expected to be a 4D activation")

    def convert(self, graph_name):
        m = self.m
        for i in m.inputs:
            if len(m.tensors[i].shape) != 4:
                raise ValueError("only 4D NHWC graph inputs are supported")
            self.nchw.add(i)
        for op in m.operators:
            a, out, o = op.inputs, op.outputs[0], op.options
            if op.name == "DEQUANTIZE":
                self.consts[out] = self.const(a[0])
            elif op.name in ("CONV_2D", "DEPTHWISE_CONV_2D"):
                self.require_nchw(a[0])
                w = self.const(a[1])
                bias = self.const(a[2]) if len(a) > 2 and a[2] >= 0 else None
                if op.name == "CONV_2D":
                    w_onnx, group = w.transpose(0, 3, 1, 2), 1
                else:
                    if o["depth_multiplier"] != 1:
                        raise ValueError("depth_multiplier != 1 is not supported")
                    w_onnx = w.transpose(3, 0, 1, 2)
                    group = w.shape[3]
                kh, kw = w.shape[1], w.shape[2]
                ins = [self.name(a[0]), self.init("w", w_onnx)]
                if bias is not None:
                    ins.append(self.init("b", bias))
                self.activated("Conv", ins, out, o["activation"], kernel_shape=[kh, kw],
                               strides=[o["stride_h"], o["stride_w"]],
                               dilations=[o["dilation_h"], o["dilation_w"]],
                               pads=self.spatial_pads(a[0], kh, kw, o), group=group)
                self.nchw.add(out)
            elif op.name == "MAX_POOL_2D":
                self.require_nchw(a[0])
                self.activated("MaxPool", [self.name(a[0])], out, o["activation"],
                               kernel_shape=[o["filter_h"], o["filter_w"]],
                               strides=[o["stride_h"], o["stride_w"]],
                               pads=self.spatial_pads(a[0], o["filter_h"], o["filter_w"], o))
                self.nchw.add(out)
            elif op.name == "ADD":
                for i in a:
                    if i in self.consts:
                        raise ValueError("ADD of a constant is not supported")
                    self.require_nchw(i)
                self.activated("Add", [self.name(i) for i in a], out, o["activation"])
                self.nchw.add(out)
            elif op.name == "PRELU":
                self.require_nchw(a[0])
                slope = self.const(a[1])
                c = m.tensors[a[0]].shape[3]
                if slope.size != c:
                    raise ValueError("PRELU slope must have one value per channel")
                self.node("PRelu", [self.name(a[0]), self.init("slope", slope.reshape(c, 1, 1))],
                          [self.name(out)])
                self.nchw.add(out)
            elif op.name == "RELU":
                self.node("Relu", [self.name(a[0])], [self.name(out)])
                if a[0] in self.nchw:
                    self.nchw.add(out)
            elif op.name == "PAD":
                self.require_nchw(a[0])
                p = self.const(a[1], np.int64).reshape(4, 2)  # NHWC rows of (before, after)
                order = [0, 3, 1, 2]
                pads = [p[k, 0] for k in order] + [p[k, 1] for k in order]
                self.node("Pad", [self.name(a[0]), self.init("pads", np.array(pads, np.int64))],
                          [self.name(out)], mode="constant")
                self.nchw.add(out)
            elif op.name == "RESHAPE":
                src = self.name(a[0])
                if a[0] in self.nchw:
                    nhwc = src + "_nhwc"
                    self.node("Transpose", [src], [nhwc], perm=[0, 2, 3, 1])
                    src = nhwc
                shape = m.tensors[out].shape
                if len(shape) == 4:
                    raise ValueError("RESHAPE to 4D is not supported")
                self.node("Reshape", [src, self.init("shape", np.array(shape, np.int64))],
                          [self.name(out)])
            elif op.name == "CONCATENATION":
                layouts = {i in self.nchw for i in a}
                if len(layouts) != 1:
                    raise ValueError("CONCATENATION of mixed layouts")
                axis = o["axis"]
                rank = len(m.tensors[a[0]].shape)
                axis = axis + rank if axis < 0 else axis
                if a[0] in self.nchw:
                    axis = NHWC_TO_NCHW_AXIS[axis]
                    self.nchw.add(out)
                self.activated("Concat", [self.name(i) for i in a], out, o["activation"],
                               axis=axis)
            else:
                raise ValueError(f"operator {op.name} is not supported")

        def value_info(i):
            s = m.tensors[i].shape
            if i in self.nchw:
                s = [s[0], s[3], s[1], s[2]]
            return helper.make_tensor_value_info(self.name(i), TensorProto.FLOAT, s)

        graph = helper.make_graph(self.nodes, graph_name, [value_info(i) for i in m.inputs],
                                  [value_info(i) for i in m.outputs], self.inits)
        model = helper.make_model(graph, producer_name="headcast tools/mediapipe/tflite_to_onnx.py",
                                  opset_imports=[helper.make_opsetid("", 11)])
        model.ir_version = 6  # opset 11's IR version; OpenCV 4.6 reads it
        onnx.checker.check_model(model)
        return model


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    with open(argv[1], "rb") as f:
        model = Model(f.read())
    name = argv[2].rsplit("/", 1)[-1].rsplit(".", 1)[0]
    onnx.save(Converter(model).convert(name), argv[2])


if __name__ == "__main__":
    main(sys.argv)
