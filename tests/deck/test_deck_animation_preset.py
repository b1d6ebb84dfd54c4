"""Which frames a deck plays for its animations (pipeline.deck.build.animation_preset)."""

from pipeline.deck.build import animation_preset
from pipeline.presets import get_preset


def test_each_deck_preset_plays_affordable_frames():
    assert animation_preset(get_preset("ci")).name == "anim_ci"  # ci renders no frames
    assert animation_preset(get_preset("final")).name == "draft"  # 1920x1080 frames would take hours
    assert animation_preset(get_preset("draft")).name == "draft"
    assert animation_preset(get_preset("ci").override(spp=64)).name == "anim_ci"
    assert animation_preset(get_preset("final").override(spp=64)).key == "final+spp=64"  # asked for: given


def test_the_deck_shows_frames_not_stills():
    for name in ("ci", "draft", "final"):
        assert animation_preset(get_preset(name)).stills is False
