#include "ui/dialogs/clip_health_dialog.h"

#include "core/kinematics/skeleton_structure.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QStyle>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>

namespace keypose::ui {
namespace {

constexpr int kRows = kRoleCount + 1;  // the 16 roles and the pelvis
const char* const kNone = "(none)";

QString roleLabel(int r)
{
    static const char* const kLabels[kRows] = {
        "Left shoulder", "Right shoulder", "Left elbow", "Right elbow", "Left wrist", "Right wrist",
        "Left finger",   "Right finger",   "Left knee",  "Right knee",  "Left ankle", "Right ankle",
        "Left toe",      "Right toe",      "Neck",       "Head",        "Pelvis (reference frame)"};
    return QObject::tr(kLabels[r]);
}

std::string roleKey(int r) { return r < kRoleCount ? std::string(roleName(static_cast<Role>(r))) : "Pelvis"; }

QString sourceText(RoleSource s, const std::string& scheme)
{
    switch (s) {
    case RoleSource::Name: return QObject::tr("joint name (%1)").arg(QString::fromStdString(scheme));
    case RoleSource::Structure: return QObject::tr("skeleton structure");
    case RoleSource::StandIn: return QObject::tr("stand-in (no such joint)");
    case RoleSource::User: return QObject::tr("your mapping");
    }
    return {};
}

QString rotationOrder(const std::vector<Channel>& channels)
{
    QString order;
    for (Channel c : channels)
        if (isRotation(c))
            order += QChar('X' + axisOf(c));
    return order;
}

}  // namespace

ClipFacts clipFileFacts(const Clip& clip)
{
    ClipFacts facts;
    for (const auto& [label, text] : clip.facts)
        facts.append({QString::fromStdString(label), QString::fromStdString(text)});
    return facts;
}

bool clipHealthNeedsAttention(const Analysis& a)
{
    if (a.roles.generic || a.roles.scheme == "by structure" || !a.roles.up.detected)
        return true;
    return std::any_of(a.warnings.begin(), a.warnings.end(), warningNeedsAttention);
}

bool warningNeedsAttention(const Warning& w)
{
    return w.code == "role-stand-in" || w.code == "sides-guessed"
        || w.code == "role-name-conflict" || w.code == "role-head-below-hips";
}

ClipHealthFacts clipHealthFacts(const Clip& clip, const Analysis& a)
{
    ClipHealthFacts f;
    const RoleMap& roles = a.roles;
    if (roles.generic)
        f.scheme = QObject::tr("not a human skeleton: generic mode (the speed of every joint "
                               "relative to the root)");
    else if (roles.scheme == "by structure")
        f.scheme = QObject::tr("no naming scheme recognised: roles from the skeleton's structure");
    else
        f.scheme = QObject::tr("naming scheme %1").arg(QString::fromStdString(roles.scheme));
    f.upAxis = QString::fromStdString(roles.up.text()) +
               (roles.up.detected ? QObject::tr(" (from the rest pose)")
                                  : QObject::tr(" (assumed: the rest pose does not show it)"));
    double unit = clip.lengthUnitToMetres;
    QString unitNote;
    if (!(unit > 0) && !roles.generic) {
        unit = guessUnitFromBodyHeight(a.bodyHeight);
        unitNote = QObject::tr(" (guessed from the body height)");
    }
    f.unit = unit > 0 ? QString::fromStdString(lengthUnitName(unit)) + unitNote : QObject::tr("unknown");
    f.bodyHeight = QObject::tr("%1 file units").arg(a.bodyHeight, 0, 'g', 4);
    if (unit > 0)
        f.bodyHeight += QObject::tr(" (about %1 m)").arg(a.bodyHeight * unit, 0, 'f', 2);
    if (roles.generic)
        f.bodyHeight += QObject::tr(", the rest pose's extent");
    f.frameRate = QObject::tr("%1 fps, %2 frames (%3 s)")
                      .arg(a.fps, 0, 'g', 4)
                      .arg(a.frames)
                      .arg(a.frames / std::max(a.fps, 1e-9), 0, 'f', 2);
    if (a.leadIn == 0 && a.leadOut == 0)
        f.leadInOut = QObject::tr("nothing excluded");
    else
        f.leadInOut = QObject::tr("first %1 and last %2 frame(s) excluded (inserted rest pose)")
                          .arg(a.leadIn)
                          .arg(a.leadOut);
    // Rotation orders: how many joints use each.
    std::map<QString, int> orders;
    int six = 0, three = 0, none = 0, ends = 0;
    const Skeleton& s = clip.skeleton;
    for (int j = 0; j < s.jointCount(); ++j) {
        if (s.endSite[j]) {
            ++ends;
            continue;
        }
        const QString order = rotationOrder(s.channels[j]);
        if (!order.isEmpty())
            ++orders[order];
        const size_t n = s.channels[j].size();
        (n == 6 ? six : n == 3 ? three : none) += 1;
    }
    QStringList parts;
    for (const auto& [order, count] : orders)
        parts << QObject::tr("%1 (%2 joints)").arg(order).arg(count);
    f.rotationOrders = (orders.size() > 1 ? QObject::tr("mixed: ") : QString()) + parts.join(", ");
    QStringList rootChannels;
    if (s.jointCount() > 0)
        for (Channel c : s.channels[0])
            rootChannels << QString::fromUtf8(channelName(c).data(), int(channelName(c).size()));
    f.channelLayout = QObject::tr("root: %1; joints with 6 channels: %2, with 3: %3, with other "
                                  "counts: %4; End Sites: %5")
                          .arg(rootChannels.isEmpty() ? QObject::tr("no channels") : rootChannels.join(' '))
                          .arg(six)
                          .arg(three)
                          .arg(none)
                          .arg(ends);
    f.attention = clipHealthNeedsAttention(a);
    return f;
}

ClipHealthDialog::ClipHealthDialog(const Clip& clip, const Analysis& a, QWidget* parent,
                                   const ClipFacts& facts)
    : QDialog(parent), m_initial(a.params.roleMap)
{
    setWindowTitle(tr("Clip Information — %1").arg(QString::fromStdString(clip.name())));
    setAccessibleName(tr("Clip information"));
    const ClipHealthFacts f = clipHealthFacts(clip, a);

    auto* form = new QFormLayout;
    auto add = [&](const QString& label, const QString& text, const char* name) {
        auto* value = new QLabel(text);
        value->setObjectName(name);
        value->setWordWrap(true);
        value->setTextInteractionFlags(Qt::TextSelectableByMouse | Qt::TextSelectableByKeyboard);
        value->setAccessibleName(label);
        form->addRow(label + ":", value);
    };
    for (const auto& [label, text] : facts)
        add(label, text, "fact");
    add(tr("Joint roles"), f.scheme, "scheme");
    add(tr("Up axis"), f.upAxis, "upAxis");
    add(tr("Length unit"), f.unit, "unit");
    add(tr("Body height"), f.bodyHeight, "bodyHeight");
    add(tr("Frame rate"), f.frameRate, "frameRate");
    add(tr("Lead-in / lead-out"), f.leadInOut, "leadInOut");
    add(tr("Rotation orders"), f.rotationOrders, "rotationOrders");
    add(tr("Channel layout"), f.channelLayout, "channelLayout");

    // Roles: the joint used (a chooser over every joint of the skeleton) and how it was chosen.
    m_roles = new QTableWidget(kRows, 3, this);
    m_roles->setObjectName("roles");
    m_roles->setAccessibleName(tr("Joint per role"));
    m_roles->setHorizontalHeaderLabels({tr("Role"), tr("Joint"), tr("Chosen by")});
    m_roles->verticalHeader()->hide();
    m_roles->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_roles->horizontalHeader()->setStretchLastSection(true);
    m_roles->setTabKeyNavigation(false);  // Tab moves between the choosers, not the cells
    QStringList joints;
    joints << tr(kNone);
    for (const auto& n : clip.skeleton.names)
        joints << QString::fromStdString(n);
    m_current.resize(kRows);
    for (int r = 0; r < kRows; ++r) {
        const int j = r < kRoleCount ? a.roles.joints[r] : a.roles.pelvis;
        m_current[r] = j >= 0 && j < clip.skeleton.jointCount() ? clip.skeleton.names[j] : "";
        auto* role = new QTableWidgetItem(roleLabel(r));
        role->setFlags(Qt::ItemIsEnabled);
        m_roles->setItem(r, 0, role);
        auto* chooser = new QComboBox;
        chooser->addItems(joints);
        chooser->setAccessibleName(tr("Joint for %1").arg(roleLabel(r)));
        chooser->setCurrentIndex(std::max(0, static_cast<int>(joints.indexOf(QString::fromStdString(m_current[r])))));
        connect(chooser, &QComboBox::currentIndexChanged, this, &ClipHealthDialog::updateApply);
        m_roles->setCellWidget(r, 1, chooser);
        const bool generic = a.roles.generic && r < kRoleCount;
        const RoleSource src = r < kRoleCount ? a.roles.source[r] : RoleSource::Structure;
        auto* how = new QTableWidgetItem(generic ? tr("not used (generic mode)")
                                                 : r == kRoleCount && a.params.roleMap.count("Pelvis")
                                                     ? tr("your mapping")
                                                     : sourceText(src, a.roles.scheme));
        how->setFlags(Qt::ItemIsEnabled);
        if (src == RoleSource::StandIn && !generic)
            how->setForeground(palette().color(QPalette::Link));
        m_roles->setItem(r, 2, how);
    }

    m_warnings = new QListWidget(this);
    m_warnings->setObjectName("warnings");
    m_warnings->setAccessibleName(tr("Warnings"));
    // Long warnings wrap inside the list, read whole without scrolling sideways (issue 15).
    m_warnings->setWordWrap(true);
    m_warnings->setTextElideMode(Qt::ElideNone);
    m_warnings->setResizeMode(QListView::Adjust);
    m_warnings->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    for (const Warning& w : a.warnings) {
        auto* item = new QListWidgetItem(QString::fromStdString(w.message), m_warnings);
        item->setToolTip(QString::fromStdString(w.code));  // docs/formats.md, "Warning codes"
        if (warningNeedsAttention(w))  // a role may be wrong: marked, and worth a look
            item->setIcon(style()->standardIcon(QStyle::SP_MessageBoxWarning));
    }
    if (a.warnings.empty())
        m_warnings->addItem(tr("No warnings."));

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
    m_apply = buttons->addButton(tr("&Apply Mapping and Re-analyse"), QDialogButtonBox::ApplyRole);
    m_apply->setObjectName("applyMapping");
    m_apply->setAccessibleName(tr("Apply the role mapping and re-analyse"));
    m_apply->setEnabled(false);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(m_apply, &QPushButton::clicked, this, [this] {
        emit mappingChosen(mapping());
        accept();
    });
    buttons->button(QDialogButtonBox::Close)->setAccessibleName(tr("Close"));

    auto* rolesLabel = new QLabel(tr("&Roles — choose a joint to change one; the mapping is "
                                     "remembered for every clip of this skeleton:"));
    rolesLabel->setBuddy(m_roles);
    rolesLabel->setWordWrap(true);
    auto* warningsLabel = new QLabel(tr("&Warnings:"));
    warningsLabel->setBuddy(m_warnings);
    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(rolesLabel);
    layout->addWidget(m_roles, 3);
    layout->addWidget(warningsLabel);
    layout->addWidget(m_warnings, 1);
    layout->addWidget(buttons);
    resize(640, 720);
}

QComboBox* ClipHealthDialog::jointChooser(int role) const
{
    return qobject_cast<QComboBox*>(m_roles->cellWidget(role, 1));
}

RoleMapping ClipHealthDialog::mapping() const
{
    RoleMapping out = m_initial;
    for (int r = 0; r < kRows; ++r) {
        const QString chosen = jointChooser(r)->currentText();
        const std::string joint = jointChooser(r)->currentIndex() == 0 ? "" : chosen.toStdString();
        if (joint == m_current[r])
            continue;
        if (joint.empty())
            out.erase(roleKey(r));
        else
            out[roleKey(r)] = joint;
    }
    return out;
}

void ClipHealthDialog::updateApply()
{
    m_apply->setEnabled(mapping() != m_initial);
}

void showClipHealth(QWidget* parent, const Clip& clip, const Analysis& analysis,
                    const std::function<void(const RoleMapping&)>& onMapping,
                    const ClipFacts& facts)
{
    ClipHealthDialog dialog(clip, analysis, parent, facts);
    RoleMapping chosen;
    bool applied = false;
    QObject::connect(&dialog, &ClipHealthDialog::mappingChosen, &dialog, [&](const RoleMapping& m) {
        chosen = m;
        applied = true;
    });
    dialog.exec();
    // Called after the dialog is closed: the caller re-analyses and saves, not behind it.
    if (applied && onMapping)
        onMapping(chosen);
}

}  // namespace keypose::ui
