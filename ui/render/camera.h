// An orbit camera around a target point, Y up: yaw/pitch/distance plus a vertical field of view.
#pragma once

#include <QMatrix4x4>
#include <QVector3D>

namespace keypose::ui {

class OrbitCamera {
public:
    QVector3D target { 0.f, 0.f, 0.f };
    float distance = 10.f;
    float yawDegrees = 35.f; // around +Y; 0 looks along -Z
    float pitchDegrees = 15.f; // above the horizon, clamped to ±89
    float fovYDegrees = 40.f;

    QVector3D eye() const;
    QVector3D forward() const; // unit vector from eye to target
    QMatrix4x4 viewMatrix() const;
    QMatrix4x4 projection(float aspect, float sceneRadius) const;

    void orbit(float dxPixels, float dyPixels);
    // Moves the target in the view plane by a drag of (dx, dy) pixels in a viewport `height`
    // pixels high, so the point under the cursor follows the cursor.
    void pan(float dxPixels, float dyPixels, float viewportHeight);
    void zoom(float wheelSteps); // > 0 moves closer
    // Puts the whole sphere (centre, radius) in view, keeping the viewing direction.
    void fit(const QVector3D& center, float radius, float aspect);
    // Looks at `center` along `viewDirection` (normalised inside), fitted to `radius`.
    void lookAlong(
        const QVector3D& center, const QVector3D& viewDirection, float radius, float aspect);
};

} // namespace keypose::ui
