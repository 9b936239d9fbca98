#include "ui/render/camera.h"

#include <QtMath>
#include <algorithm>
#include <cmath>

namespace keypose::ui {

QVector3D OrbitCamera::forward() const
{
    const float yaw = qDegreesToRadians(yawDegrees);
    const float pitch = qDegreesToRadians(pitchDegrees);
    return QVector3D(
        -std::sin(yaw) * std::cos(pitch), -std::sin(pitch), -std::cos(yaw) * std::cos(pitch));
}

QVector3D OrbitCamera::eye() const
{
    return target - distance * forward();
}

QMatrix4x4 OrbitCamera::viewMatrix() const
{
    QMatrix4x4 m;
    m.lookAt(eye(), target, QVector3D(0.f, 1.f, 0.f));
    return m;
}

QMatrix4x4 OrbitCamera::projection(float aspect, float sceneRadius) const
{
    // Near/far follow the distance so depth precision suits cm and ASF units alike.
    const float nearPlane = std::max(distance * 0.01f, distance - 4.f * sceneRadius) * 0.5f;
    const float farPlane = distance + 6.f * sceneRadius + 1e-3f;
    QMatrix4x4 m;
    m.perspective(fovYDegrees, aspect > 0.f ? aspect : 1.f, std::max(nearPlane, 1e-4f), farPlane);
    return m;
}

void OrbitCamera::orbit(float dxPixels, float dyPixels)
{
    yawDegrees -= 0.4f * dxPixels;
    yawDegrees = std::fmod(yawDegrees, 360.f);
    pitchDegrees = std::clamp(pitchDegrees + 0.3f * dyPixels, -89.f, 89.f);
}

void OrbitCamera::pan(float dxPixels, float dyPixels, float viewportHeight)
{
    const float unitsPerPixel = 2.f * distance * std::tan(qDegreesToRadians(fovYDegrees) * 0.5f)
        / std::max(viewportHeight, 1.f);
    const QVector3D f = forward();
    const QVector3D right = QVector3D::crossProduct(f, QVector3D(0.f, 1.f, 0.f)).normalized();
    const QVector3D up = QVector3D::crossProduct(right, f).normalized();
    target += (-dxPixels * right + dyPixels * up) * unitsPerPixel;
}

void OrbitCamera::zoom(float wheelSteps)
{
    distance *= std::pow(0.88f, wheelSteps);
}

void OrbitCamera::fit(const QVector3D& center, float radius, float aspect)
{
    target = center;
    const float halfY = qDegreesToRadians(fovYDegrees) * 0.5f;
    const float halfX = std::atan(std::tan(halfY) * std::max(aspect, 1e-3f));
    const float half = std::min(halfX, halfY);
    distance = std::max(radius, 1e-4f) / std::sin(half) * 1.05f;
}

void OrbitCamera::lookAlong(
    const QVector3D& center, const QVector3D& viewDirection, float radius, float aspect)
{
    const QVector3D d = viewDirection.normalized();
    pitchDegrees = qRadiansToDegrees(std::asin(std::clamp(-d.y(), -1.f, 1.f)));
    yawDegrees = qRadiansToDegrees(std::atan2(-d.x(), -d.z()));
    fit(center, radius, aspect);
}

} // namespace keypose::ui
