"""Paper B's object detector (Sec. II-A): an SSD in torch, trained on generated table-world images.

One module per concept, each importing torch itself (this package's ``__init__`` imports nothing,
so a node module may name the package without loading torch):

- :mod:`.boxes`: box conversions, IoU, the default boxes of each feature map, matching ground truth
  to default boxes, and the offset encoding with SSD's variances;
- :mod:`.nms`: greedy non-maximum suppression (torchvision's operators do not load beside this torch);
- :mod:`.model`: the network: a small convolutional backbone, multiscale feature maps and the 3x3
  convolution predictors of class scores and box offsets;
- :mod:`.loss`: the multibox loss (smooth L1 on offsets, softmax cross-entropy with 3:1 hard
  negative mining);
- :mod:`.train`: augmentation, targets, the optimiser step and checkpoints (the data itself is
  made by the evaluation layer, ``clutterbt.bench.detection_data``, which may use the simulator);
- :mod:`.detector`: :class:`~.detector.Detector`, ``load(path)`` (default: the shipped weights,
  ``weights/ssd_table.pt``) and ``detect(rgb) -> list[Detection]``.

Image frame everywhere: pixels of the image given, ``u`` right, ``v`` down, boxes ``(u0, v0, u1, v1)``
as pixel *edges* (a box covering columns 10..19 has ``u0 = 10``, ``u1 = 20``). See docs/detection.md.
"""
