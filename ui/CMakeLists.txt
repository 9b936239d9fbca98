# keypose_ui: Qt widgets, models, GL rendering.
