"""VGN's network: the published state dict loads unchanged, the fast forward gives the same
outputs, and a missing or wrong weights file is a one-line error naming the file and the fix."""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F
from icub_grasp_env.errors import WeightsFileError
from icub_grasp_env.planning.upsampled_conv import coarse_kernels, upsampled_conv
from icub_grasp_env.planning.vgn_net import VGNNet, load_vgn


@pytest.mark.parametrize("kernel", [3, 5])
def test_a_convolution_of_an_upsampled_volume_equals_its_coarse_form(kernel):
    generator = torch.Generator().manual_seed(kernel)
    x = torch.rand(2, 3, 6, 5, 4, generator=generator)
    weight = torch.randn(4, 3, kernel, kernel, kernel, generator=generator)
    bias = torch.randn(4, generator=generator)
    fine = F.conv3d(F.interpolate(x, (12, 10, 8)), weight, bias, padding=kernel // 2)
    coarse = upsampled_conv(x, coarse_kernels(weight), bias)
    torch.testing.assert_close(coarse, fine, atol=1e-5, rtol=1e-5)


def test_the_fast_forward_gives_the_network_outputs():
    torch.manual_seed(0)
    net = VGNNet().eval()
    tsdf = torch.rand(1, 1, 40, 40, 40)
    with torch.inference_mode():
        for plain, fast in zip(net(tsdf), net.fast_forward(tsdf), strict=True):
            assert plain.shape == fast.shape
            torch.testing.assert_close(fast, plain, atol=1e-5, rtol=1e-4)


def test_the_published_weights_load_with_every_key(vgn_weights):
    published = torch.load(vgn_weights, map_location="cpu", weights_only=True)
    net = load_vgn(vgn_weights)
    assert list(net.state_dict()) == list(published)
    for key, value in published.items():
        torch.testing.assert_close(net.state_dict()[key], value, atol=0, rtol=0)


def test_a_missing_file_says_where_to_get_the_weights(tmp_path):
    with pytest.raises(WeightsFileError) as error:
        load_vgn(tmp_path / "vgn_conv.pth")
    message = str(error.value)
    assert "\n" not in message
    assert str(tmp_path / "vgn_conv.pth") in message
    assert "ethz-asl/vgn" in message and "vgn_conv.pth" in message


@pytest.mark.parametrize(
    ("change", "named"),
    [
        (lambda s: s.pop("conv_rot.bias"), "conv_rot.bias missing"),
        (lambda s: s.update({"conv_qual.weight": torch.zeros(2, 16, 5, 5, 5)}), "conv_qual.weight"),
        (lambda s: s.update({"head.weight": torch.zeros(1)}), "head.weight unexpected"),
    ],
)
def test_a_wrong_file_names_the_file_and_its_first_mismatching_key(tmp_path, change, named):
    state = VGNNet().state_dict()
    change(state)
    path = tmp_path / "other.pth"
    torch.save(state, path)
    with pytest.raises(WeightsFileError) as error:
        load_vgn(path)
    message = str(error.value)
    assert "\n" not in message
    assert str(path) in message and named in message and "ethz-asl/vgn" in message


def test_a_file_that_is_no_state_dict_is_one_line(tmp_path):
    path = tmp_path / "vgn_conv.pth"
    path.write_bytes(b"not a torch file")
    with pytest.raises(WeightsFileError, match="is not a torch state dict") as error:
        load_vgn(path)
    assert "\n" not in str(error.value)
