"""pvn3d_ref: the PyTorch reference of PVN3D inference for pvn3d-vk, and its file formats.

config (the full / tiny configurations as NetworkConfig JSON), pointnet2_ops (FPS, ball query,
grouping, 3-NN as our shaders compute them), resnet_psp / pointnet2 / densefusion / model (the
network under the official module names), safetensors_io / model_file (the model file),
safe_load / checkpoint (official checkpoints), calibrate / scene / golden / sensitivity (golden
data and the evidence for its tolerance).
"""
